// What a VitePress site needs for the ekf-slam widgets: Vue told that `ekf-*` tags are
// custom elements (so it renders them as they are and sets bound values as their
// properties), and Vite's dev server told not to pre-bundle the package (which would move
// its modules away from the .wasm files they load beside them). `vitepress build` needs
// only the first.
import { defineConfig } from 'vitepress';

export default defineConfig({
  title: 'Course notes: EKF SLAM',
  description: 'Two pages of a course site with the chapter’s widgets.',
  srcExclude: ['README.md'],
  head: [['link', { rel: 'icon', href: 'data:,' }]],
  vue: { template: { compilerOptions: { isCustomElement: (tag) => tag.startsWith('ekf-') } } },
  vite: { optimizeDeps: { exclude: ['ekf-slam'] } },
  themeConfig: {
    nav: [
      { text: 'The loop', link: '/' },
      { text: 'Association', link: '/association' },
    ],
    sidebar: [
      { text: 'The loop and its NEES', link: '/' },
      { text: 'Association and clutter', link: '/association' },
    ],
  },
});
