// The widgets as a course author gets them: `npm pack` of pkg/, installed offline into
// scratch projects, and driven in Chromium three ways — bundled by Vite from
// `import 'ekf-slam/widgets'` (and one element alone), loaded unbundled from another
// origin as from a CDN (CORS enabled, workers included), and the example course page
// (examples/course-page/) built and served by Vite. No console error in any of them.
// Needs pkg/ with its widgets (bash scripts/build-pkg.sh).
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { cpSync, mkdirSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { build, createServer } from 'vite';
import { defs } from '../../scripts/attribute-defs.mjs';
import { clickButton, launch, num, outDir, root, settled, staticServer, waitRun, waitState, watchedPage } from './harness.mjs';
import { exampleProject, npm, packPackage, pkgDir } from './scratch.mjs';

const { ELEMENTS } = defs;

let browser;
let scratch;
let tgz;
let packed;
const servers = [];

before(async () => {
  ({ scratch, tgz, packed } = packPackage('ekf-widgets-'));
  browser = await launch();
});

after(async () => {
  await browser?.close();
  for (const s of servers) await s.close();
  if (scratch) rmSync(scratch, { recursive: true, force: true });
});

/** A fresh project in the scratch folder with the tarball installed (offline: it has no
 * dependencies). */
function project(name, files) {
  const dir = join(scratch, name);
  mkdirSync(dir, { recursive: true });
  writeFileSync(join(dir, 'package.json'), JSON.stringify({ name, private: true, type: 'module' }));
  for (const [f, text] of Object.entries(files)) writeFileSync(join(dir, f), text);
  npm(['install', '--offline', tgz], dir);
  return dir;
}

/** Every widget on `page` does its job: the lab steps, a Monte Carlo and a scaling run
 * finish in their worker, the real run loads (once scrolled to) and replays. */
async function driveAll(page) {
  for (const tag of ['ekf-loop-lab', 'ekf-poisoned-web']) {
    await waitState(page, tag, ['ready']);
    await clickButton(page, tag, '+100 steps');
    await settled(page, tag);
    assert.equal(await num(page, tag, 'data-step'), 100, tag);
  }
  await waitState(page, 'ekf-nees-chart', ['ready']);
  await clickButton(page, 'ekf-nees-chart', 'Run Monte Carlo');
  await waitRun(page, 'ekf-nees-chart', 'monte-carlo', ['done'], 60000);
  const [lo, hi] = (await page.getAttribute('ekf-nees-chart', 'data-band')).split(',').map(Number);
  assert.ok(lo < 3 && hi > 3, `band [${lo}, ${hi}]`);
  await waitState(page, 'ekf-scaling-meter', ['ready']);
  await clickButton(page, 'ekf-scaling-meter', 'Measure');
  await waitRun(page, 'ekf-scaling-meter', 'measurement', ['done'], 60000);
  assert.equal(await num(page, 'ekf-scaling-meter', 'data-points'), 4);
  await page.locator('ekf-real-data').scrollIntoViewIfNeeded();
  await waitState(page, 'ekf-real-data', ['ready']);
  await clickButton(page, 'ekf-real-data', '+60 s');
  await settled(page, 'ekf-real-data');
  assert.ok((await num(page, 'ekf-real-data', 'data-t')) >= 60);
  // The figure table starts in its worker and fills its first rows (then is stopped: the
  // whole table is figures.test.mjs's).
  await waitState(page, 'ekf-figures', ['ready']);
  await clickButton(page, 'ekf-figures', 'Compute the table');
  await page.waitForFunction(() => Number(document.querySelector('ekf-figures').getAttribute('data-rows-done')) > 0, null, { timeout: 60000 });
  await clickButton(page, 'ekf-figures', 'Stop');
}

/** Tags for every element, with short runs. */
const TAGS = `
<ekf-loop-lab seed="2"></ekf-loop-lab>
<ekf-nees-chart runs="5"></ekf-nees-chart>
<ekf-scaling-meter max-n="30"></ekf-scaling-meter>
<ekf-poisoned-web clutter-rate="1"></ekf-poisoned-web>
<ekf-real-data mode="known"></ekf-real-data>
<ekf-figures></ekf-figures>`;

describe('the packed package', () => {
  test('holds the widgets: one module per element and one for all, their types, the data, uPlot bundled in', () => {
    const files = new Map(packed.files.map((f) => [f.path, f.size]));
    const rows = [...files].sort(([a], [b]) => a.localeCompare(b)).map(([p, s]) => `${p} ${s}`);
    console.log(`${packed.filename}: ${packed.size} bytes packed, ${packed.unpackedSize} unpacked\n  ${rows.join('\n  ')}`);
    for (const f of ['widgets/index.js', 'widgets/index.d.ts', 'widgets/data/utias-compact.json', 'widgets/LICENSE-uPlot'])
      assert.ok(files.has(f), f);
    const pkg = JSON.parse(readFileSync(`${pkgDir}/package.json`, 'utf8'));
    for (const el of ELEMENTS) {
      const name = el.tag.replace(/^ekf-/, '');
      assert.ok(files.has(`widgets/${name}.js`) && files.has(`widgets/${name}.d.ts`), name);
      assert.deepEqual(pkg.exports[`./widgets/${name}`], { types: `./widgets/${name}.d.ts`, default: `./widgets/${name}.js` });
    }
    // Bundlers must keep `import 'ekf-slam/widgets'`: its modules are side effects.
    assert.ok(pkg.sideEffects.includes('./widgets/*.js'));
    // Every import of the widgets' modules is relative (a browser can load them from any
    // folder or origin), and the package's own module is imported, not copied.
    for (const f of readdirSync(`${pkgDir}/widgets`).filter((f) => f.endsWith('.js'))) {
      const code = readFileSync(`${pkgDir}/widgets/${f}`, 'utf8');
      for (const [, spec] of code.matchAll(/(?:^|[;\s])(?:import|export)\s[^'"]*?from\s*["']([^"']+)["']/g))
        assert.match(spec, /^\.\.?\//, `${f} imports ${spec}`);
      // (The worker's script alone carries its own copy, as text.)
      if (!f.startsWith('shared-worker-source')) assert.ok(!code.includes('Falling back to `WebAssembly.instantiate`'), `${f} holds a copy of the wasm glue`);
    }
  });
});

describe('bundled by Vite from the installed package', () => {
  let url;
  let dir;

  before(async () => {
    dir = project('bundled', {
      'index.html': `<!doctype html><meta charset="utf-8"><link rel="icon" href="data:,"><title>bundled</title><script type="module" src="./main.js"></script>${TAGS}`,
      'main.js': `import 'ekf-slam/widgets';\n`,
      'one.html': `<!doctype html><meta charset="utf-8"><link rel="icon" href="data:,"><title>one</title><script type="module" src="./one.js"></script><ekf-loop-lab></ekf-loop-lab>`,
      'one.js': `import { EkfLoopLab } from 'ekf-slam/widgets/loop-lab';\nwindow.__lab = EkfLoopLab;\n`,
    });
    await build({
      root: dir,
      configFile: false,
      logLevel: 'warn',
      build: { outDir: 'dist', rollupOptions: { input: { index: join(dir, 'index.html'), one: join(dir, 'one.html') } } },
    });
    const s = await staticServer(join(dir, 'dist'));
    servers.push(s);
    url = s.url;
  });

  test('import "ekf-slam/widgets": every element works, with no console error', async () => {
    const assets = readdirSync(join(dir, 'dist/assets'));
    console.log(`Vite emitted: ${assets.join(', ')}`);
    // One asset per module of the package, shared by the package's own imports and the widgets.
    assert.deepEqual(
      assets.filter((a) => a.endsWith('.wasm')).map((a) => a.replace(/-[\w-]{8}\.wasm$/, '.wasm')).sort(),
      ['ekf_slam_bg.wasm', 'ekf_slam_runs_bg.wasm'],
    );
    assert.ok(assets.some((a) => a.startsWith('utias-compact')), 'the real-data export is an asset');
    const w = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await w.page.goto(url);
    await driveAll(w.page);
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });

  test('its types: a strict TypeScript page, a React 19 TSX page and a Vue props object type-check against widgets/*.d.ts', () => {
    writeFileSync(
      join(dir, 'page.ts'),
      `import { EkfLoopLab } from 'ekf-slam/widgets/loop-lab';
import { ELEMENTS, initWasm, type WidgetState, type SeedPoolResult, type NeesResult } from 'ekf-slam/widgets';
const lab: EkfLoopLab = document.createElement('ekf-loop-lab');
// @ts-expect-error: another element's type
const wrong: EkfLoopLab = document.createElement('ekf-nees-chart');
const nees = document.querySelector('ekf-nees-chart')!;
const names: string[] = ELEMENTS.flatMap((e) => e.attributes.map((a) => a.name));
const ekf = await initWasm();
const f = new ekf.EkfSlam({});
// Properties: the attributes' (typed as they accept), the read-only ones.
lab.seed = 3;
lab.straightLengthM = 20;
lab.diagonalOnly = true;
nees.runs = 12;
const state: WidgetState = lab.state;
const pool: SeedPoolResult | null = lab.seedPoolResult;
// @ts-expect-error: a flag is a boolean
lab.diagonalOnly = 'yes';
// @ts-expect-error: the state is read-only
lab.state = 'ready';
// Events, with their details typed per element.
nees.addEventListener('ekf-run-done', (e) => {
  if (e.detail.run === 'monteCarlo') {
    const runs: NeesResult[] = e.detail.result;
    const band: [number, number] = runs[0].band;
    void band;
  } else {
    const lengths: number = e.detail.result.points.length;
    void lengths;
  }
});
lab.addEventListener('ekf-lap', (e) => void (e.detail.readouts.claimedSigmaM + e.detail.step));
// @ts-expect-error: the loop lab has no such run
lab.addEventListener('ekf-run-done', (e) => e.detail.run === 'monteCarlo');
document.addEventListener('ekf-fault', (e) => void e);
export const n: number = f.dim + names.length + lab.childElementCount + nees.childElementCount + wrong.childElementCount + (pool ? 1 : 0) + state.length;
`,
    );
    // React 19's JSX (the repository's @types/react) and Vue's templates (its vue), typed
    // by the package's generated jsx.d.ts and vue.d.ts.
    writeFileSync(
      join(dir, 'react.tsx'),
      `import type {} from 'ekf-slam/widgets/jsx';
export const page = (
  <main>
    <ekf-loop-lab seed={3} straightLengthM={20} diagonalOnly onekf-lap={(e) => void e.detail.readouts.mapRmseM} />
    <ekf-nees-chart runs={12} onekf-run-done={(e) => void (e.detail.run === 'monteCarlo' && e.detail.result[0].band[0])} />
    {/* @ts-expect-error: runs is a number */}
    <ekf-nees-chart runs="many" />
  </main>
);
`,
    );
    writeFileSync(
      join(dir, 'vue.ts'),
      `import type {} from 'ekf-slam/widgets/vue';
import type { GlobalComponents } from 'vue';
type Props = InstanceType<GlobalComponents['ekf-nees-chart']>['$props'];
export const p: Props = { runs: 12, seed: 5, onEkfRunDone: (e) => void e.detail.seconds };
// @ts-expect-error: runs is a number
export const q: Props = { runs: 'many' };
`,
    );
    writeFileSync(
      join(dir, 'tsconfig.json'),
      JSON.stringify({
        compilerOptions: {
          target: 'ES2022',
          module: 'ESNext',
          moduleResolution: 'Bundler',
          strict: true,
          noEmit: true,
          jsx: 'react-jsx',
          lib: ['ES2022', 'DOM', 'esnext.disposable'],
          skipLibCheck: false,
        },
        files: ['page.ts', 'react.tsx', 'vue.ts'],
      }),
    );
    try {
      execFileSync(`${root}node_modules/.bin/tsc`, ['-p', dir], { encoding: 'utf8' });
    } catch (e) {
      assert.fail(`tsc: ${e.stdout}${e.stderr}`);
    }
  });

  test('one element imported alone defines only that one', async () => {
    const w = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await w.page.goto(`${url}one.html`);
    await waitState(w.page, 'ekf-loop-lab', ['ready']);
    const defined = await w.page.evaluate((tags) => tags.filter((t) => customElements.get(t)), ELEMENTS.map((e) => e.tag));
    assert.deepEqual(defined, ['ekf-loop-lab']);
    assert.ok(await w.page.evaluate(() => window.__lab === customElements.get('ekf-loop-lab')));
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });
});

describe('unbundled, from another origin (as from a CDN)', () => {
  test('a plain module script on one origin loads the widgets from another; the workers run', async () => {
    // The CDN: the installed package's files under a versioned path, with CORS.
    const cdnRoot = join(scratch, 'cdn');
    const dir = project('cdn-source', {});
    cpSync(join(dir, 'node_modules/ekf-slam'), join(cdnRoot, 'npm/ekf-slam@0.1.0'), { recursive: true });
    const cdn = await staticServer(cdnRoot, { cors: true });
    servers.push(cdn);
    // The course site: one page, nothing of the package.
    const site = join(scratch, 'site');
    mkdirSync(site, { recursive: true });
    const base = `${cdn.url}npm/ekf-slam@0.1.0/`;
    writeFileSync(
      join(site, 'index.html'),
      `<!doctype html><meta charset="utf-8"><link rel="icon" href="data:,"><title>site</title>
<script type="module" src="${base}widgets/index.js"></script>
<script type="module">
  // The page's own code and the widgets share the package's module, by the same URL.
  import init, { EkfSlam } from '${base}ekf_slam.js';
  await init();
  const f = new EkfSlam({});
  window.__dim = f.dim;
  f.free();
</script>${TAGS}`,
    );
    const page = await staticServer(site);
    servers.push(page);
    assert.notEqual(new URL(page.url).origin, new URL(cdn.url).origin);
    const w = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await w.page.goto(page.url);
    await driveAll(w.page);
    assert.equal(await w.page.evaluate(() => window.__dim), 3);
    const fromCdn = cdn.requests.filter((p) => p.endsWith('.wasm') || p.endsWith('.json'));
    console.log(`from the CDN origin: ${cdn.requests.length} requests, ${fromCdn.join(', ')}`);
    // Each binary once, for the page, the widgets and the workers.
    const wasm = cdn.requests.filter((p) => p.endsWith('.wasm'));
    assert.equal(wasm.length, 2, wasm.join(', '));
    for (const f of ['/ekf_slam_bg.wasm', '/runs/ekf_slam_runs_bg.wasm']) assert.equal(wasm.filter((p) => p.endsWith(f)).length, 1, `${f}: ${wasm.join(', ')}`);
    assert.ok(cdn.requests.some((p) => p.endsWith('/widgets/data/utias-compact.json')));
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });
});

describe('the example course page', () => {
  let dir;

  before(() => {
    // A clean copy with the packed package installed (Vite is the repository's).
    dir = exampleProject('course-page', scratch, tgz);
  });

  /** The example's own checks: two widgets that work, and its plot drawn from the filter. */
  async function checkCoursePage(page) {
    for (const tag of ['ekf-loop-lab', 'ekf-nees-chart']) await waitState(page, tag, ['ready']);
    const defined = await page.evaluate((tags) => tags.filter((t) => customElements.get(t)), ELEMENTS.map((e) => e.tag));
    assert.deepEqual(defined, ['ekf-loop-lab', 'ekf-nees-chart']);
    await clickButton(page, 'ekf-loop-lab', '+100 steps');
    await settled(page, 'ekf-loop-lab');
    assert.equal(await num(page, 'ekf-loop-lab', 'data-seed'), 3);
    await clickButton(page, 'ekf-nees-chart', 'Run Monte Carlo');
    await waitRun(page, 'ekf-nees-chart', 'monte-carlo', ['done'], 60000);
    // σ_k √k = σ₁: the filter averages k independent sightings.
    const sigma = JSON.parse(await page.locator('#averaging svg').getAttribute('data-sigmas'));
    assert.equal(sigma.length, 30);
    sigma.forEach((s, i) => assert.ok(Math.abs(s * Math.sqrt(i + 1) - sigma[0]) <= 1e-9 * sigma[0], `σ_${i + 1} = ${s}`));
    assert.equal(await page.locator('#averaging path').count(), 2);
    assert.match(await page.locator('#averaging figcaption').textContent(), /they agree to/);
  }

  test('built with Vite and served: both widgets and the page’s own EkfSlam plot work', async () => {
    await build({ root: dir, configFile: join(dir, 'vite.config.js'), logLevel: 'warn' });
    const s = await staticServer(join(dir, 'dist'));
    servers.push(s);
    const w = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await w.page.goto(s.url);
    await checkCoursePage(w.page);
    await w.page.screenshot({ path: `${outDir}/course-page.png`, fullPage: true });
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });

  test('in Vite’s dev server, as its README says to run it', async () => {
    const server = await createServer({ root: dir, configFile: join(dir, 'vite.config.js'), logLevel: 'warn', server: { port: 0, host: '127.0.0.1' } });
    await server.listen();
    try {
      const w = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
      await w.page.goto(server.resolvedUrls.local[0]);
      await checkCoursePage(w.page);
      assert.deepEqual(w.problems, []);
      await w.context.close();
    } finally {
      await server.close();
    }
  });
});
