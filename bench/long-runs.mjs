// The page's long runs on 1 and on 2 workers (not a test): each run of the built page
// (web/dist) started by its button in headless Chromium, with the element's `workers`
// attribute at 1 and at 2, in the same browser, each in a fresh context (a cold page:
// the module compiled again, the workers started again), so the two differ in the pool
// alone. The runs are the widgets' own at their defaults: exercise 4's seed pool, the
// NEES chart's Monte Carlo (at the runs a band of half the width needs, the package's
// `runsForBandFraction(40, 0.95, 0.5)`) and its loop-length sweep, exercises 6's and
// 7's sweeps, and the figure table, full and quick.
//
// Each run is measured in `--rounds` rounds (5 unless told), the worker counts taking
// turns (1, 2 | 2, 1 | 1, 2 …), because a shared host's speed drifts over minutes: the
// same cells on one worker have taken anywhere from 1× to 1.6× as long a few minutes
// apart on this project's machine. The speed-up of a round is its 1-worker time over its
// 2-worker time, measured back to back; the run's speed-up is the median of its rounds'.
//
// Recorded per round and worker count: the wall time the widget reports
// (`ekf-run-done`'s `detail.seconds`), the pool's own account of it (`detail.pool`:
// set-up, the page thread's time in the pool's handlers, the cells' time in the
// workers, the longest cell), every gap between animation frames on the page while the
// run was under way (the page thread only draws progress: a gap over 50 ms is a stall a
// reader sees), and the page's long tasks (over 50 ms, from a `longtask`
// PerformanceObserver: a gap with no long task of the page's is time the page was not
// given a core, not work of its own). Then per run the median of each quantity over
// the rounds, the speed-up, and the serial fraction s — set-up and the page thread's
// work, over the one-worker time — with the speed-up it allows on 8 cores,
// 1 / (s + (1 − s)/8). Writes bench-output/bench-long-runs.json (the `long_runs` object
// of bench.json).
//
//   node bench/long-runs.mjs [--dist web/dist] [--only seedPool,figures] [--rounds 5]
import { mkdirSync, writeFileSync, existsSync } from 'node:fs';
import { resolve, dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { loadavg } from 'node:os';
import { launch } from '../tests/browser/harness.mjs';
import { slam } from '../tests/node/load.mjs';
import { serve } from './serve.mjs';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const arg = (name, dflt) => {
  const i = process.argv.indexOf(name);
  return i >= 0 ? process.argv[i + 1] : dflt;
};
const dist = resolve(root, arg('--dist', 'web/dist'));
if (!existsSync(join(dist, 'index.html'))) throw new Error(`${dist} has no index.html: run npm run web:build`);
const ROUNDS = Number(arg('--rounds', '5'));
if (!Number.isInteger(ROUNDS) || ROUNDS < 1) throw new Error(`--rounds must be a whole number ≥ 1, not ${arg('--rounds')}`);
const only = arg('--only', '')
  .split(',')
  .filter(Boolean);

/** Frames slower than this are stalls a reader sees. */
const GAP_MS = 50;
const WORKERS = [1, 2];
const CORES = 8;

const halfBandRuns = slam.NeesLab.runsForBandFraction(40, 0.95, 0.5);
const RUNS = [
  { name: 'seed pool (exercise 4)', run: 'seedPool', tag: 'ekf-loop-lab', attribute: 'pool', button: /^Pool \d+ seeds$/ },
  {
    name: `Monte Carlo, ${halfBandRuns} runs (the runs a band of half the width needs)`,
    run: 'monteCarlo',
    tag: 'ekf-nees-chart',
    attribute: 'monte-carlo',
    button: 'Run Monte Carlo',
    set: { runs: String(halfBandRuns) },
  },
  { name: 'loop-length sweep (exercise 5)', run: 'loopSweep', tag: 'ekf-nees-chart', attribute: 'sweep', button: 'Sweep loop lengths' },
  { name: 'gate sweep (exercise 6)', run: 'gateSweep', tag: 'ekf-poisoned-web', attribute: 'gate-sweep', button: 'Sweep gates' },
  { name: 'clutter sweep (exercise 7)', run: 'clutterSweep', tag: 'ekf-poisoned-web', attribute: 'clutter-sweep', button: 'Sweep clutter' },
  { name: 'figure table, full', run: 'figures', key: 'figures', tag: 'ekf-figures', attribute: 'figures', button: 'Compute the table' },
  { name: 'figure table, quick', run: 'figures', key: 'figuresQuick', tag: 'ekf-figures', attribute: 'figures', button: 'Compute the table', set: { quick: '' } },
].filter((r) => !only.length || only.includes(r.key ?? r.run));

/** Installed before the page's scripts: keeps every `ekf-run-done` detail, and every gap
 * between animation frames and every long task of the page from `__gaps.from` on. */
function instrument() {
  globalThis.__done = [];
  document.addEventListener('ekf-run-done', (e) => globalThis.__done.push({ run: e.detail.run, seconds: e.detail.seconds, pool: e.detail.pool ?? null }));
  const g = { from: Infinity, last: null, gaps: [], longTasks: [] };
  globalThis.__gaps = g;
  new PerformanceObserver((list) => {
    for (const e of list.getEntries()) if (e.startTime >= g.from) g.longTasks.push(e.duration);
  }).observe({ type: 'longtask' });
  const frame = (t) => {
    if (g.last !== null && t >= g.from) g.gaps.push(t - g.last);
    g.last = t;
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
}

/** One run of `r` on `workers` workers, in a fresh context. */
async function measure(r, workers) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
  await context.addInitScript(instrument);
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(server.url, { waitUntil: 'load' });
  await page.waitForFunction((t) => document.querySelector(t)?.getAttribute('data-state') === 'ready', r.tag, { timeout: 60000, polling: 100 });
  await page.evaluate(
    ([t, set]) => {
      const e = document.querySelector(t);
      for (const [k, v] of Object.entries(set)) e.setAttribute(k, v);
      e.scrollIntoView();
    },
    [r.tag, { workers: String(workers), ...(r.set ?? {}) }],
  );
  await page.waitForTimeout(500);
  await page.evaluate(() => {
    globalThis.__gaps.from = performance.now();
    globalThis.__gaps.gaps = [];
    globalThis.__gaps.longTasks = [];
  });
  await page.locator(r.tag).getByRole('button', { name: r.button, exact: typeof r.button === 'string' }).click();
  await page.waitForFunction(
    ([t, a]) => ['done', 'error'].includes(document.querySelector(t).getAttribute(`data-${a}-state`)),
    [r.tag, r.attribute],
    { timeout: 20 * 60000, polling: 200 },
  );
  const state = await page.getAttribute(r.tag, `data-${r.attribute}-state`);
  if (state !== 'done') throw new Error(`${r.name} on ${workers} worker(s): ${state} (${await page.getAttribute(r.tag, 'data-error')}; ${errors.join('; ')})`);
  const m = await page.evaluate(
    ([run, limit]) => {
      const d = globalThis.__done.filter((x) => x.run === run).at(-1);
      const { gaps, longTasks } = globalThis.__gaps;
      globalThis.__gaps.from = Infinity;
      return {
        ...d,
        frames: gaps.length,
        max_frame_gap_ms: Math.max(0, ...gaps),
        gaps_over: gaps.filter((x) => x > limit).length,
        long_tasks: longTasks.length,
        longest_task_ms: Math.max(0, ...longTasks),
      };
    },
    [r.run, GAP_MS],
  );
  await context.close();
  load.push(loadavg()[0]);
  if (m.pool?.workers !== workers) throw new Error(`${r.name}: asked for ${workers} worker(s), the run used ${m.pool?.workers}`);
  console.error(
    `${r.name}, ${workers} worker(s): ${m.seconds.toFixed(2)} s (set-up ${m.pool.setupSeconds.toFixed(2)} s, page ${m.pool.mainSeconds.toFixed(2)} s, ` +
      `cells ${m.pool.cellSeconds.toFixed(1)} s in ${m.pool.cells}, longest ${m.pool.longestCellSeconds.toFixed(2)} s); ` +
      `largest frame gap ${m.max_frame_gap_ms.toFixed(0)} ms (${m.gaps_over} over ${GAP_MS} ms of ${m.frames}); ` +
      `${m.long_tasks} long tasks of the page, the longest ${m.longest_task_ms.toFixed(0)} ms`,
  );
  return {
    seconds: m.seconds,
    setup_seconds: m.pool.setupSeconds,
    page_seconds: m.pool.mainSeconds,
    cell_seconds: m.pool.cellSeconds,
    longest_cell_seconds: m.pool.longestCellSeconds,
    cells: m.pool.cells,
    frames: m.frames,
    max_frame_gap_ms: m.max_frame_gap_ms,
    frames_over_50ms: m.gaps_over,
    long_tasks_over_50ms: m.long_tasks,
    longest_task_ms: m.longest_task_ms,
    errors,
  };
}

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const h = s.length >> 1;
  return s.length % 2 ? s[h] : (s[h - 1] + s[h]) / 2;
};

/** A worker count's rounds in one record: the median of each time, the worst frame gap
 * and longest task, the gaps and long tasks over 50 ms summed over the rounds. */
function summary(xs) {
  const med = (k) => median(xs.map((x) => x[k]));
  return {
    seconds: med('seconds'),
    setup_seconds: med('setup_seconds'),
    page_seconds: med('page_seconds'),
    cell_seconds: med('cell_seconds'),
    longest_cell_seconds: med('longest_cell_seconds'),
    cells: med('cells'),
    frames: xs.reduce((n, x) => n + x.frames, 0),
    max_frame_gap_ms: Math.max(...xs.map((x) => x.max_frame_gap_ms)),
    frames_over_50ms: xs.reduce((n, x) => n + x.frames_over_50ms, 0),
    long_tasks_over_50ms: xs.reduce((n, x) => n + x.long_tasks_over_50ms, 0),
    longest_task_ms: Math.max(...xs.map((x) => x.longest_task_ms)),
    errors: xs.flatMap((x) => x.errors),
  };
}

const server = await serve({ root: dist, gzip: true });
const browser = await launch();
const version = browser.version();
const load = [loadavg()[0]];
const results = [];
try {
  for (const r of RUNS) {
    const rounds = [];
    for (let round = 0; round < ROUNDS; round++) {
      const by = {};
      for (const workers of round % 2 ? [...WORKERS].reverse() : WORKERS) by[workers] = await measure(r, workers);
      rounds.push(by);
      console.error(`${r.name}, round ${round + 1} of ${ROUNDS}: ${(by[1].seconds / by[2].seconds).toFixed(2)}× on 2 workers`);
    }
    const by = Object.fromEntries(WORKERS.map((w) => [w, summary(rounds.map((x) => x[w]))]));
    const speedups = rounds.map((x) => x[1].seconds / x[2].seconds);
    const one = by[1];
    const serial = (one.setup_seconds + one.page_seconds) / one.seconds;
    results.push({
      name: r.name,
      run: r.run,
      key: r.key ?? r.run,
      element: r.tag,
      workers: by,
      speedup_2: median(speedups),
      speedup_2_rounds: speedups,
      cell_growth_rounds: rounds.map((x) => x[2].cell_seconds / x[1].cell_seconds),
      serial_fraction: serial,
      speedup_bound_8: 1 / (serial + (1 - serial) / CORES),
      longest_cell_share: one.longest_cell_seconds / one.seconds,
      rounds,
    });
    const x = results.at(-1);
    console.error(
      `${r.name}: ${x.speedup_2.toFixed(2)}× on 2 workers (median of ${speedups.map((v) => v.toFixed(2)).join(', ')}); ` +
        `serial fraction ${(100 * serial).toFixed(1)} %, at most ${x.speedup_bound_8.toFixed(1)}× on ${CORES}`,
    );
  }
} finally {
  await browser.close();
  await server.close();
}

const json = {
  browser: `Chromium ${version}`,
  workers: WORKERS,
  rounds: ROUNDS,
  cores_for_bound: CORES,
  frame_gap_limit_ms: GAP_MS,
  load_average: load,
  definitions: {
    rounds: 'each run measured this many times on each worker count, the counts taking turns (1, 2 | 2, 1 | …); the per-count figures are medians over the rounds, the frame gaps and long tasks the worst (and, over 50 ms, the sum) of all rounds',
    seconds: "the run's wall time as its widget reports it (ekf-run-done's detail.seconds): button press to result",
    speedup_2: "the median over the rounds of the round's 1-worker seconds over its 2-worker seconds, measured back to back",
    cell_growth_rounds: "each round's cells' summed time on 2 workers over that on 1",
    setup_seconds: 'start → the first cell begins in a worker (the page instance and merges, the workers and their instances)',
    page_seconds: "the page thread's time in the pool's handlers over the run: merging each cell, handing out cells, drawing partial results",
    cell_seconds: "every cell's time in its worker, summed",
    serial_fraction: '(set-up + page thread) / one-worker seconds: the part no worker count shortens',
    speedup_bound_8: '1 / (s + (1 − s) / 8), Amdahl’s bound on 8 cores for that serial fraction',
    longest_cell_share: 'the longest cell over the one-worker seconds: no pool finishes sooner than that cell',
    max_frame_gap_ms: 'the largest gap between animation frames on the page while the run was under way',
    long_tasks_over_50ms: "the page thread's long tasks (a longtask PerformanceObserver) while the run was under way",
  },
  runs: results,
};
mkdirSync(resolve(root, 'bench-output'), { recursive: true });
writeFileSync(resolve(root, 'bench-output/bench-long-runs.json'), JSON.stringify(json, null, 2) + '\n');
console.error('wrote bench-output/bench-long-runs.json');
