// The page measurements (not a test): cold loads of the built page (web/dist, as
// `npm run web:build` leaves it) in headless Chromium, served by bench/serve.mjs, which
// gzips like a real host and counts the bytes it sends. Each load is a fresh browser
// context (empty cache) at 1280×800 with the page's top in view, and lasts until the
// network has been idle for a second after the first widget was drawn. Recorded per
// load, then as medians over the loads:
// - bytes: the response bodies the server sent during the load, as sent (gzip where
//   the host compresses), in total and by kind (wasm, JavaScript, data, the rest);
// - first_widget_drawn_ms: from navigation start until the first widget of the page (in
//   document order) has left data-state "loading" and one of its canvases holds a painted
//   pixel, read in the first animation frame that shows it;
// - all_widgets_ready_ms: until every widget has left "loading";
// - utias_export_fetched: whether the load fetched the UTIAS export (data/utias-*.json);
// - runs_module_fetched: whether it fetched the package's runs module (ekf_slam_runs_bg*.wasm),
//   which only a long run or the real-data widget asks for.
// Writes bench-output/bench-page.json (the `page` object of bench.json).
//
//   node bench/page.mjs [--loads 5] [--dist web/dist]
import { readFileSync, writeFileSync, mkdirSync, existsSync, readdirSync } from 'node:fs';
import { resolve, dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';
import { execFileSync } from 'node:child_process';
import { launch } from '../tests/browser/harness.mjs';
import { serve, GZIP_LEVEL } from './serve.mjs';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const arg = (name, dflt) => {
  const i = process.argv.indexOf(name);
  return i >= 0 ? process.argv[i + 1] : dflt;
};
const loads = Number(arg('--loads', 5));
const dist = resolve(root, arg('--dist', 'web/dist'));
if (!existsSync(join(dist, 'index.html'))) throw new Error(`${dist} has no index.html: run npm run web:build`);

/** Installed before any script of the page: watches the widgets frame by frame. */
function instrument() {
  const m = { firstReady: null, firstDrawn: null, firstTag: null, allReady: null, widgets: 0 };
  globalThis.__pageBench = m;
  const widgets = () => [...document.querySelectorAll('*')].filter((e) => e.localName.startsWith('ekf-'));
  const left = (e) => {
    const s = e.getAttribute('data-state');
    return s !== null && s !== 'loading';
  };
  const painted = (e) => {
    for (const c of e.shadowRoot?.querySelectorAll('canvas') ?? []) {
      if (!c.width || !c.height) continue;
      const ctx = c.getContext('2d');
      if (!ctx) continue;
      const d = ctx.getImageData(0, 0, c.width, c.height).data;
      for (let i = 3; i < d.length; i += 4) if (d[i] !== 0) return true;
    }
    return false;
  };
  const frame = () => {
    const now = performance.now();
    const ws = widgets();
    m.widgets = ws.length;
    if (ws.length) {
      if (m.firstReady === null && left(ws[0])) m.firstReady = now;
      if (m.firstReady !== null && m.firstDrawn === null && painted(ws[0])) {
        m.firstDrawn = now;
        m.firstTag = ws[0].localName;
      }
      if (m.allReady === null && ws.every(left)) m.allReady = now;
    }
    if (m.firstDrawn === null || m.allReady === null) requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
}

const kind = (path) =>
  path.endsWith('.wasm') ? 'wasm' : /\.m?js$/.test(path) ? 'javascript' : path.endsWith('.json') ? 'data' : 'other';
const median = (xs) => {
  const v = xs.filter((x) => typeof x === 'number').sort((a, b) => a - b);
  if (!v.length) return null;
  const k = v.length >> 1;
  return v.length % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
};

const server = await serve({ root: dist, gzip: true });
const browser = await launch();
const version = browser.version();
const runs = [];
try {
  for (let k = 0; k < loads; k++) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    await context.addInitScript(instrument);
    const page = await context.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    server.reset();
    await page.goto(server.url, { waitUntil: 'load' });
    await page.waitForFunction(() => globalThis.__pageBench?.firstDrawn !== null, null, { timeout: 60000, polling: 50 });
    // The load lasts until the network has been idle for a second.
    let count = -1;
    for (let idle = 0; idle < 1000; ) {
      await page.waitForTimeout(250);
      const c = server.stats().length;
      idle = c === count ? idle + 250 : 0;
      count = c;
    }
    const m = await page.evaluate(() => globalThis.__pageBench);
    const timing = await page.evaluate(() => {
      const nav = performance.getEntriesByType('navigation')[0];
      return { dom_content_loaded_ms: nav?.domContentLoadedEventEnd ?? null, load_event_ms: nav?.loadEventEnd ?? null };
    });
    const files = server.stats();
    const byKind = { wasm: 0, javascript: 0, data: 0, other: 0 };
    for (const f of files) byKind[kind(f.path)] += f.bytes;
    runs.push({
      bytes: files.reduce((a, f) => a + f.bytes, 0),
      bytes_uncompressed: files.reduce((a, f) => a + f.raw, 0),
      bytes_by_kind: byKind,
      requests: files.length,
      first_widget: m.firstTag,
      widgets: m.widgets,
      first_widget_drawn_ms: m.firstDrawn,
      all_widgets_ready_ms: m.allReady,
      ...timing,
      utias_export_fetched: files.some((f) => /\/data\/utias[^/]*\.json$/.test(f.path)),
      runs_module_fetched: files.some((f) => /ekf_slam_runs_bg[^/]*\.wasm$/.test(f.path)),
      files,
      errors,
    });
    console.error(
      `page load ${k + 1}/${loads}: ${runs.at(-1).bytes} bytes in ${files.length} requests, first widget drawn at ` +
        `${m.firstDrawn?.toFixed(0)} ms, all ready at ${m.allReady?.toFixed(0)} ms, UTIAS export ${runs.at(-1).utias_export_fetched ? 'fetched' : 'not fetched'}, runs module ${runs.at(-1).runs_module_fetched ? 'fetched' : 'not fetched'}`,
    );
    await context.close();
  }
} finally {
  await browser.close();
  await server.close();
}

// The package's two modules as scripts/build-pkg.sh reports them (raw and gzip -9), and the
// page's copies as served.
const gzip9 = (buf) => execFileSync('gzip', ['-9c'], { input: buf }).length;
const packaged = (path) => {
  const file = resolve(root, path);
  if (!existsSync(file)) return null;
  const raw = readFileSync(file);
  return { path, bytes: raw.length, gzip9_bytes: gzip9(raw) };
};
const served = (prefix) => {
  const file = readdirSync(join(dist, 'assets')).find((f) => f.startsWith(prefix) && f.endsWith('.wasm'));
  if (!file) return null;
  const raw = readFileSync(join(dist, 'assets', file));
  return { path: `web/dist/assets/${file}`, bytes: raw.length, gzip_bytes: gzipSync(raw, { level: GZIP_LEVEL }).length };
};
const json = {
  loads,
  viewport: '1280×800, the page top in view',
  server: `bench/serve.mjs: gzip level ${GZIP_LEVEL} for text, JSON, JavaScript and wasm`,
  browser: `Chromium ${version}`,
  definitions: {
    bytes: 'response bodies sent during the load, as sent (gzip where the host compresses)',
    first_widget_drawn_ms:
      'navigation start → the first widget (document order) has left data-state "loading" and a canvas of it holds a painted pixel (first animation frame that shows it)',
    all_widgets_ready_ms: 'navigation start → every widget has left data-state "loading"',
    utias_export_fetched: 'the load fetched data/utias-*.json',
    runs_module_fetched: "the load fetched the package's runs module (ekf_slam_runs_bg*.wasm)",
  },
  median: {
    bytes: median(runs.map((r) => r.bytes)),
    bytes_uncompressed: median(runs.map((r) => r.bytes_uncompressed)),
    bytes_wasm: median(runs.map((r) => r.bytes_by_kind.wasm)),
    bytes_javascript: median(runs.map((r) => r.bytes_by_kind.javascript)),
    bytes_data: median(runs.map((r) => r.bytes_by_kind.data)),
    bytes_other: median(runs.map((r) => r.bytes_by_kind.other)),
    requests: median(runs.map((r) => r.requests)),
    first_widget_drawn_ms: median(runs.map((r) => r.first_widget_drawn_ms)),
    all_widgets_ready_ms: median(runs.map((r) => r.all_widgets_ready_ms)),
    dom_content_loaded_ms: median(runs.map((r) => r.dom_content_loaded_ms)),
  },
  first_widget: runs[0]?.first_widget ?? null,
  utias_export_fetched: runs.some((r) => r.utias_export_fetched),
  runs_module_fetched: runs.some((r) => r.runs_module_fetched),
  wasm: {
    // `gzip -9`, as scripts/build-pkg.sh reports them: the main module every widget needs
    // first, and the runs module fetched on demand.
    package: packaged('pkg/ekf_slam_bg.wasm'),
    package_runs: packaged('pkg/runs/ekf_slam_runs_bg.wasm'),
    page: served('ekf_slam_bg'),
    page_runs: served('ekf_slam_runs_bg'),
  },
  runs: runs.map(({ files, ...r }, i) => (i === 0 ? { ...r, files } : r)),
};
mkdirSync(resolve(root, 'bench-output'), { recursive: true });
writeFileSync(resolve(root, 'bench-output/bench-page.json'), JSON.stringify(json, null, 2) + '\n');
console.error(`wrote bench-output/bench-page.json (median ${json.median.bytes} bytes, first widget drawn at ${json.median.first_widget_drawn_ms?.toFixed(0)} ms)`);
