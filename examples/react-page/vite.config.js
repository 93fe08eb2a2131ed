// A React page without a React plugin: Vite's esbuild compiles the JSX. The one setting
// ekf-slam needs: the dev server must not pre-bundle the package (which would move its
// modules away from the .wasm files they load beside them).
export default {
  esbuild: { jsx: 'automatic' },
  optimizeDeps: { exclude: ['ekf-slam'] },
};
