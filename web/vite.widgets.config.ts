// Builds the widgets into the npm package: pkg/widgets/, beside the wasm package's own
// module (run by scripts/build-pkg.sh after wasm-pack).
//
//   widgets/index.js        defines every element (`import 'ekf-slam/widgets'`)
//   widgets/<element>.js    defines one (`import 'ekf-slam/widgets/loop-lab'`, …)
//   widgets/shared-*.js     what they share (uPlot is bundled in: no dependency to install)
//   widgets/*.d.ts          the elements' types, generated from web/src/attributes.ts
//   widgets/data/           the UTIAS export <ekf-real-data> loads by default
//
// Every file sits in widgets/ itself, so one relative URL is right from any of them: the
// widgets import the package's modules as `../ekf_slam.js` and `../runs/ekf_slam_runs.js`
// (not copies: a course page's own `import init from 'ekf-slam'` gets the same instance)
// and fetch `../ekf_slam_bg.wasm`, `../runs/ekf_slam_runs_bg.wasm` and `data/…` with
// `new URL(…, import.meta.url)`, which a bundler (Vite, webpack)
// rewrites to its emitted assets and a browser resolves against wherever the files are
// served from (a CDN path, another origin). The worker's script is a module of text
// (`shared-worker-source.js`), loaded with the first background job.
import { defineConfig, type Plugin } from 'vite';
import { copyFileSync, mkdirSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { resolve } from 'node:path';
import { workerSource } from './vite-plugins';
import { ELEMENTS, accepted, defaultText, type ElementDef } from './src/attributes';

const here = fileURLToPath(new URL('.', import.meta.url));
const pkg = resolve(here, '../pkg');
const out = resolve(pkg, 'widgets');
/** The package's modules, as the widgets import them from widgets/. */
const glues = new Map([
  [resolve(pkg, 'ekf_slam.js'), '../ekf_slam.js'],
  [resolve(pkg, 'runs/ekf_slam_runs.js'), '../runs/ekf_slam_runs.js'],
]);
/** Their binaries, as wasm.ts names them and as widgets/ sees them. */
const binaries = [
  ['../../pkg/ekf_slam_bg.wasm', '../ekf_slam_bg.wasm'],
  ['../../pkg/runs/ekf_slam_runs_bg.wasm', '../runs/ekf_slam_runs_bg.wasm'],
];

/** The element's module name: `ekf-loop-lab` → `loop-lab`. */
const moduleName = (el: ElementDef) => el.tag.replace(/^ekf-/, '');
/** Its class: `ekf-loop-lab` → `EkfLoopLab`. */
const className = (el: ElementDef) => el.tag.replace(/(^|-)([a-z])/g, (_, __, c: string) => c.toUpperCase());

/** The package's modules stay the package's: imported from beside widgets/, never bundled. */
function packageModule(): Plugin {
  return {
    name: 'ekf-package-module',
    enforce: 'pre',
    async resolveId(source, importer, opts) {
      if (!source.endsWith('/pkg/ekf_slam.js') && !source.endsWith('/pkg/runs/ekf_slam_runs.js')) return null;
      const r = await this.resolve(source, importer, { ...opts, skipSelf: true });
      if (!r || !glues.has(r.id)) this.error(`${source} from ${importer} is not one of ${[...glues.keys()].join(', ')}`);
      return { id: r.id, external: true };
    },
    transform(code, id) {
      if (!id.endsWith('/web/src/wasm.ts')) return null;
      // Each binary beside its module, seen from widgets/; the comment keeps Vite from
      // inlining it here (a consuming bundler still emits it as an asset).
      for (const [path, fromWidgets] of binaries) {
        const from = `new URL('${path}', import.meta.url)`;
        if (!code.includes(from)) this.error(`wasm.ts no longer says ${from}`);
        code = code.replace(from, `new URL(/* @vite-ignore */ '${fromWidgets}', import.meta.url)`);
      }
      return code;
    },
    // The output's `new URL(…, import.meta.url)` are for the consuming bundler to emit:
    // without the comment that kept this build from doing it.
    renderChunk(code) {
      return code.replaceAll('/* @vite-ignore */', '');
    },
  };
}

/** The elements' declarations, from their attribute definitions. */
function declarations(): string {
  const doc = (el: ElementDef) =>
    [
      `/**`,
      ` * \`<${el.tag}>\`, the chapter's ${el.title}. Attributes (the package's \`${el.api}\` config field in brackets):`,
      ...el.attributes.map(
        (a) =>
          ` * - \`${a.name}\`${a.field ? ` (\`${a.field}\`)` : ''}${a.aliases?.length ? `, alias ${a.aliases.map((x) => `\`${x}\``).join(', ')}` : ''}: ${accepted(a)}, default ${defaultText(a)}. ${a.description}`,
      ),
      ` */`,
    ].join('\n');
  return `// Generated from web/src/attributes.ts by web/vite.widgets.config.ts; do not edit.
// Importing this module defines every element.

${ELEMENTS.map((el) => `${doc(el)}\nexport declare class ${className(el)} extends HTMLElement {\n  readonly tagName: '${el.tag.toUpperCase()}';\n}`).join('\n\n')}

/** Instantiates the package's wasm module, once per page; every widget awaits it. */
export declare function initWasm(): Promise<typeof import('../ekf_slam.js')>;

/** Instantiates the package's runs module (the long runs and the real-data replay), once per page, on the first call. */
export declare function initRuns(): Promise<typeof import('../runs/ekf_slam_runs.js')>;

/** Every element's tag, title and attribute definitions (what the README's table shows). */
export declare const ELEMENTS: readonly {
  tag: string;
  title: string;
  api: string;
  attributes: readonly {
    name: string;
    field?: string;
    aliases?: readonly string[];
    type:
      | { kind: 'number'; min: number; max: number; integer?: boolean; unit?: string }
      | { kind: 'stops'; values: readonly number[]; unit?: string }
      | { kind: 'choice'; values: readonly string[] }
      | { kind: 'flag' }
      | { kind: 'url' };
    default: number | string | boolean | null;
    defaultText?: string;
    description: string;
  }[];
}[];

declare global {
  interface HTMLElementTagNameMap {
${ELEMENTS.map((el) => `    '${el.tag}': ${className(el)};`).join('\n')}
  }
}
`;
}

/** Writes the declarations and copies the data and uPlot's licence beside the modules. */
function packageFiles(): Plugin {
  return {
    name: 'ekf-package-files',
    apply: 'build',
    closeBundle() {
      writeFileSync(resolve(out, 'index.d.ts'), declarations());
      for (const el of ELEMENTS) {
        const header = `// Generated by web/vite.widgets.config.ts; do not edit. Importing this module defines <${el.tag}>.\n`;
        writeFileSync(resolve(out, `${moduleName(el)}.d.ts`), `${header}export { ${className(el)} } from './index.js';\n`);
      }
      mkdirSync(resolve(out, 'data'), { recursive: true });
      copyFileSync(resolve(here, 'public/data/utias-compact.json'), resolve(out, 'data/utias-compact.json'));
      copyFileSync(resolve(here, '../node_modules/uplot/LICENSE'), resolve(out, 'LICENSE-uPlot'));
    },
  };
}

export default defineConfig({
  root: here,
  publicDir: false,
  plugins: [workerSource(), packageModule(), packageFiles()],
  build: {
    outDir: out,
    emptyOutDir: true,
    target: 'es2022',
    minify: true,
    assetsInlineLimit: 0,
    lib: {
      entry: Object.fromEntries([
        ['index', resolve(here, 'src/main.ts')],
        ...ELEMENTS.map((el) => [moduleName(el), resolve(here, `src/${moduleName(el)}.ts`)]),
      ]),
      formats: ['es'],
    },
    rollupOptions: {
      output: {
        entryFileNames: '[name].js',
        chunkFileNames: 'shared-[name].js',
        paths: (id) => glues.get(id) ?? id,
      },
    },
  },
});
