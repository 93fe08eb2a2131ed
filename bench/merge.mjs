// Puts bench.json together from the benchmark's halves (not a test): the native half
// (examples/bench_native), wasm under Node (bench/run.mjs), wasm in Chromium
// (bench/browser.mjs), the page loads (bench/page.mjs) and the page's long runs on 1 and 2
// workers (bench/long-runs.mjs), each from its file in
// bench-output/; prints the tables and writes bench-output/bench.json, and with --commit
// its committed copy docs/bench.json (the README's performance section is generated from
// that file by scripts/readme-performance.mjs).
//
//   node bench/merge.mjs [--commit]
import { readFileSync, writeFileSync, mkdirSync, existsSync } from 'node:fs';
import { resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { cpus } from 'node:os';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const commit = process.argv.includes('--commit');

/** The core's clock in MHz: Node's, else Linux's /proc/cpuinfo (virtual machines often give
 * Node 0), else null. */
function cpuMhz() {
  if (cpus()[0]?.speed) return cpus()[0].speed;
  try {
    const m = readFileSync('/proc/cpuinfo', 'utf8').match(/^cpu MHz\s*:\s*([\d.]+)/m);
    return m ? Math.round(Number(m[1])) : null;
  } catch {
    return null;
  }
}
const part = (name, required) => {
  const p = resolve(root, `bench-output/bench-${name}.json`);
  if (!existsSync(p)) {
    if (required) throw new Error(`${p} is missing: run scripts/bench.sh`);
    return undefined;
  }
  return JSON.parse(readFileSync(p, 'utf8'));
};
const wasm = part('wasm', true);
const native = part('native', true);
// A full run needs every half; a partial one (scripts/bench.sh --sizes) may lack some.
const browser = part('browser', commit);
const page = part('page', commit);
const longRuns = part('long-runs', commit);

const bench = {
  wasm,
  browser,
  native,
  page,
  long_runs: longRuns,
  meta: {
    date: new Date().toISOString().slice(0, 10),
    node: wasm.runtime?.node,
    browser: browser?.runtime?.browser,
    cpu: cpus()[0]?.model ?? 'unknown',
    // The clock the README counts flops per cycle at (MHz, as the OS reports it).
    cpu_mhz: cpuMhz(),
    cores: cpus().length,
    load_average: wasm.runtime?.load_average,
    method: wasm.method ?? native.method,
  },
};

// The tables.
const fmt = (v) => (v === undefined || v === null ? '—' : v >= 100 ? v.toFixed(0) : v >= 1 ? v.toFixed(2) : v.toPrecision(3));
for (const platform of ['wasm', 'browser', 'native']) {
  const p = bench[platform];
  if (!p) continue;
  const quantities = Object.keys(p.min);
  const ns = Object.keys(p.update).map(Number).sort((a, b) => a - b);
  console.log(`\n${platform} (ms per operation)`);
  console.log(['N', ...quantities].join('\t'));
  for (const n of ns) console.log([n, ...quantities.map((q) => fmt(p[q][n]))].join('\t'));
  if (p.js_packed) {
    console.log('N\tjs_packed/update\tjs_textbook/update');
    for (const n of ns) console.log(`${n}\t${(p.js_packed[n] / p.update[n]).toFixed(2)}\t${(p.js_textbook[n] / p.update[n]).toFixed(1)}`);
  }
}
for (const platform of ['wasm', 'browser', 'native']) {
  const a = bench[platform]?.association;
  if (!a) continue;
  console.log(`\n${platform}: one frame's association (µs), individual ML / JCBB (JCBB nodes)`);
  const ns = Object.keys(a.individual_k2 ?? {}).map(Number).sort((x, y) => x - y);
  const ks = Object.keys(a.jcbb_nodes).map((k) => k.slice(1));
  console.log(['N', ...ks.map((k) => `k = ${k}`)].join('\t'));
  for (const n of ns) {
    const cell = (k) => `${(a[`individual_k${k}`][n] * 1e3).toFixed(2)} / ${(a[`jcbb_k${k}`][n] * 1e3).toFixed(2)} (${a.jcbb_nodes[`k${k}`][n]})`;
    console.log([n, ...ks.map(cell)].join('\t'));
  }
}
for (const platform of ['wasm', 'browser', 'native']) {
  const p = bench[platform];
  for (const [n, c] of Object.entries(p?.covariance_check ?? {})) {
    console.log(`\n${platform}: covariance check at N = ${n}: ${fmt(c.median)} ms (minimum ${fmt(c.min)}, ${c.checks} checks)`);
  }
  for (const [n, f] of Object.entries(p?.update_forms ?? {})) {
    const forms = Object.keys(f).filter((k) => k !== 'min');
    console.log(`${platform}: update forms at N = ${n} (ms; minimum): ${forms.map((k) => `${k} ${fmt(f[k])} (${fmt(f.min[k])})`).join('  ')}; guarded / probe ${(f.guarded / f.probe).toFixed(2)} (${(f.min.guarded / f.min.probe).toFixed(2)})`);
  }
}
const sums = ['wasm', 'browser', 'native'].filter((k) => bench[k]).map((k) => `${k} ${bench[k].folding.checksum}`);
console.log(`\ndeterminism: checksums ${sums.join(', ')}`);
if (page) console.log(`page: ${JSON.stringify(page.median)}`);
for (const r of longRuns?.runs ?? []) {
  const [one, two] = [r.workers[1], r.workers[2]];
  console.log(`${r.name}: ${fmt(one.seconds)} s on 1 worker, ${fmt(two.seconds)} s on 2 (${r.speedup_2.toFixed(2)}×); serial ${(100 * r.serial_fraction).toFixed(1)} %, ≤ ${r.speedup_bound_8.toFixed(1)}× on 8`);
}

const text = JSON.stringify(bench, null, 2) + '\n';
mkdirSync(resolve(root, 'bench-output'), { recursive: true });
writeFileSync(resolve(root, 'bench-output/bench.json'), text);
if (commit) {
  mkdirSync(resolve(root, 'docs'), { recursive: true });
  writeFileSync(resolve(root, 'docs/bench.json'), text);
  console.error('wrote bench-output/bench.json and docs/bench.json');
} else {
  console.error('wrote bench-output/bench.json (docs/bench.json left as it was)');
}
