// Writes the performance section of docs/performance.md (between <!-- BEGIN performance -->
// and <!-- END performance -->) from the benchmark's committed JSON, docs/bench.json. Every
// number in the section comes from that file; nothing else in the page is touched.
//
//   node scripts/readme-performance.mjs           rewrite the section
//   node scripts/readme-performance.mjs --check   exit 1 if the section is stale
import { readFileSync, writeFileSync } from 'node:fs';
import { resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const bench = JSON.parse(readFileSync(resolve(root, 'docs/bench.json'), 'utf8'));
/** How often a pool tells the page its progress (ms): the constant in web/src/pool.ts. */
const poolProgressMs = Number(readFileSync(resolve(root, 'web/src/pool.ts'), 'utf8').match(/POOL_PROGRESS_MS = (\d+);/)?.[1] ?? NaN);
const readmePath = resolve(root, 'docs/performance.md');
const readme = readFileSync(readmePath, 'utf8');
const BEGIN = '<!-- BEGIN performance -->';
const END = '<!-- END performance -->';

/** The kernels' tables: the workload's own quantities. */
const quantities = [
  ['update', '(a) update'],
  ['textbook', '(b) textbook'],
  ['probe', '(c) probe'],
  ['predict', '(d) predict'],
  ['birth', '(e) birth'],
  ['step_joint', '(f) step, joint'],
  ['step_sequential', '(f) step, sequential'],
  ['sweep_rank8', "(f') the joint step's sweep"],
  ['floor_rank8', '(g) rank-8 floor'],
];

/** Milliseconds with three significant digits (µs below 0.1 ms). */
function ms(v) {
  if (v === undefined || v === null) return '—';
  if (v < 0.1) return `${(v * 1000).toPrecision(3)} µs`;
  return `${v.toPrecision(3)} ms`;
}
const ratio = (v, digits = 2) => (Number.isFinite(v) ? v.toFixed(digits) : '—');
const mb = (b) => `${(b / 1e6).toFixed(1)} MB`;
const kb = (b) => `${(b / 1000).toFixed(1)} kB`;
const sci = (v) => (v === 0 ? '0' : v.toExponential(1).replace('e', ' × 10^').replace(/\^(-?\d+)/, '<sup>$1</sup>'));
const sizesOf = (p) => Object.keys(p.update).map(Number).sort((a, b) => a - b);

function kernelTable(p) {
  const lines = [];
  lines.push(`| N | ${quantities.map(([, h]) => h).join(' | ')} | (b)/(a) | (a)/(c) |`);
  lines.push(`| ---: | ${quantities.map(() => '---:').join(' | ')} | ---: | ---: |`);
  for (const n of sizesOf(p)) {
    const cells = quantities.map(([q]) => ms(p[q]?.[n]));
    lines.push(`| ${n} | ${cells.join(' | ')} | ${ratio(p.textbook[n] / p.update[n], 1)} | ${ratio(p.update[n] / p.probe[n])} |`);
  }
  return lines.join('\n');
}

const w = bench.wasm;
const br = bench.browser;
const nat = bench.native;
const page = bench.page;
const longRuns = bench.long_runs;
const m = bench.meta ?? {};
const at = 1000;
const engines = [
  ['Node', w],
  ['Chromium', br],
].filter(([, p]) => p);

/** wasm against the JavaScript peers, every engine side by side. */
function peerTable() {
  const head = engines.map(([e]) => `${e}: (a) wasm | (h) js_packed | (i) js_textbook | (h)/(a) | (i)/(a)`).join(' | ');
  const lines = [`| N | ${head} |`, `| ---: | ${engines.map(() => '---: | ---: | ---: | ---: | ---:').join(' | ')} |`];
  for (const n of sizesOf(w)) {
    const cells = engines.map(([, p]) =>
      [ms(p.update[n]), ms(p.js_packed?.[n]), ms(p.js_textbook?.[n]), ratio(p.js_packed?.[n] / p.update[n], 1), ratio(p.js_textbook?.[n] / p.update[n], 0)].join(' | '),
    );
    lines.push(`| ${n} | ${cells.join(' | ')} |`);
  }
  return lines.join('\n');
}

/** The targets on one engine's results `p`, read with `get(platform, quantity, N)`. */
function targets(p, get) {
  const q = (name, n) => get(p, name, n);
  const big = [500, 1000, 2000].filter((n) => p.update[n] !== undefined);
  const speedups = big.map((n) => q('textbook', n) / q('update', n));
  const rows = [
    ['wasm (a) ≥ 4 × faster than js_packed at N = 1000', q('js_packed', at) / q('update', at), (v) => v >= 4, (v) => `${ratio(v, 1)} ×`],
    ['wasm (a) ≥ 20 × faster than js_textbook at N = 1000', q('js_textbook', at) / q('update', at), (v) => v >= 20, (v) => `${ratio(v, 0)} ×`],
    ['joint 4-observation step ≤ 1.6 × (g) rank-8 floor at N = 1000', q('step_joint', at) / q('floor_rank8', at), (v) => v <= 1.6, (v) => `${ratio(v)} ×`],
    [
      '(b)/(a) ≥ 10 at N ≥ 500',
      Math.min(...speedups),
      (v) => v >= 10,
      () => big.map((n, i) => `${ratio(speedups[i], 1)} (N = ${n})`).join(', '),
    ],
    ['(a)/(c) ≤ 0.9 at N = 1000', q('update', at) / q('probe', at), (v) => v <= 0.9, (v) => ratio(v)],
    ['wasm (a) within 1.3 × native at N = 1000', q('update', at) / get(nat, 'update', at), (v) => v <= 1.3, (v) => `${ratio(v)} ×`],
    ['prediction < 1 % of an update at N = 1000', q('predict', at) / q('update', at), (v) => v < 0.01, (v) => `${ratio(100 * v)} %`],
  ];
  return rows.map(([name, v, ok, show]) => ({ name, text: show(v), ok: ok(v) }));
}
const mark = (ok) => (ok ? 'yes' : '**no**');
const byEngine = engines.map(([, p]) => ({
  median: targets(p, (pl, q, n) => pl[q]?.[n]),
  min: pl_min(p) ? targets(p, (pl, q, n) => pl.min?.[q]?.[n]) : null,
}));
function pl_min(p) {
  return p.min && nat.min;
}
const targetRows = byEngine[0].median
  .map((t, i) => {
    const cells = byEngine.map((e) => `${e.median[i].text} | ${mark(e.median[i].ok)} | ${e.min ? e.min[i].text : '—'}`);
    return `| ${t.name} | ${cells.join(' | ')} |`;
  })
  .join('\n');
const targetHead = `| target | ${engines.map(([e]) => `${e}, median | met | ${e}, minimum`).join(' | ')} |`;
const targetRule = `| --- | ${engines.map(() => '--- | :---: | ---').join(' | ')} |`;

// The checks of the JavaScript peers: the largest error over every N, per engine and peer.
const worstCheck = (p) =>
  Math.max(...['js_textbook', 'js_packed'].flatMap((k) => Object.values(p.js_check?.[k] ?? {})).filter(Number.isFinite));
const checkText = engines.map(([e, p]) => `${sci(worstCheck(p))} in ${e}`).join(', ');

/** Why (h)/(a) has a ceiling in this run: (a) must read and write every stored entry of the
 * triangle once, and the probe (c) measures what reading and writing an entry costs here. */
/** What the joint step spends beyond (g): its sweep alone (f') and the rest, per engine. */
function jointStepBound() {
  const parts = [['Node', w], ['Chromium', br], ['native', nat]]
    .filter(([, p]) => p?.sweep_rank8?.[at] !== undefined)
    .map(([e, p]) => {
      const [step, sweep, floor] = [p.step_joint[at], p.sweep_rank8[at], p.floor_rank8[at]];
      return `${e} ${ratio(step / floor)} × (g) = sweep ${ratio(sweep / floor)} × + the rest ${ratio((step - sweep) / floor)} ×`;
    });
  if (parts.length === 0) return '';
  return `What bounds the joint step, at N = ${at} on this run's ${m.cpu ?? 'CPU'} (${m.cores ?? '?'} cores): ${parts.join('; ')}.
(f') is the step's one rank-8 sweep of Σ alone, so "the rest" is everything else a step does: the prediction, the
gather of ΣHᵀ (five columns of Σ per observation, one cache line per row of the triangle: latency-bound), S and
its inverse, the gain, the mean and the form's checks on the diagonal. The sweep is above (g) because it does more
than (g)'s arithmetic: its gains do not all fit in the 16 vector registers, so its code reloads them beside the
loads and stores of Σ and ΣHᵀ, and the loads, not the multiplies, set its pace on a core that issues two per cycle.
The kernel's documentation (\`downdate_row_quad\` in src/filter/covariance.rs) counts the instructions of
TurboFan's code for it and lists the other forms of the sweep that were timed against it, each slower.`;
}

function ceilingText() {
  const n = 3 + 2 * at;
  const stored = (n * (n + 1)) / 2;
  const rows = engines
    .filter(([, p]) => p.js_packed?.[at] && p.update?.[at] && p.probe?.[at])
    .map(([e, p]) => {
      const floor = (p.probe[at] * stored) / (n * n);
      return `under ${e} ${ms(floor)}, so (h)/(a) ≤ ${ratio(p.js_packed[at] / floor, 1)} × ((a) takes ${ratio(p.update[at] / floor)} × that)`;
    });
  if (!rows.length) return '';
  return (
    ` And (a) cannot go much further down: it reads and writes each of the triangle's ${stored.toLocaleString('en')} entries once,` +
    ` and at the probe's cost per entry ((c) reads and writes n² of them) that alone takes ${rows.join('; ')}.` +
    ` A target of 4 × over js_packed asks for more than this machine's memory moves at that rate, for any kernel that` +
    ` reads and writes each entry once.`
  );
}

function pageSection() {
  if (!page) return 'Not measured in this run.';
  const md = page.median;
  const pkg = page.wasm?.package;
  const runsPkg = page.wasm?.package_runs;
  const lines = [
    `Generated from the \`page\` object (\`node bench/page.mjs\`, run by \`npm run bench\`): ${page.loads} cold loads of the built`,
    `page (\`web/dist\`) in ${page.browser}, each in a fresh browser context (empty cache), ${page.viewport}, served by`,
    `${page.server.replace(/^bench\/serve\.mjs: /, '`bench/serve.mjs`, which compresses as a real host does: ')}; medians over the loads.`,
    '',
    '| quantity | median |',
    '| --- | ---: |',
    `| bytes transferred (response bodies as sent) | ${kb(md.bytes)} in ${md.requests} requests (uncompressed ${kb(md.bytes_uncompressed)}) |`,
    `| of which the wasm module | ${kb(md.bytes_wasm)} |`,
    `| of which JavaScript | ${kb(md.bytes_javascript)} |`,
    `| of which data (JSON) | ${kb(md.bytes_data)} |`,
    `| first widget drawn (\`<${page.first_widget}>\`) | ${md.first_widget_drawn_ms?.toFixed(0)} ms |`,
    `| every widget out of \`loading\` | ${md.all_widgets_ready_ms?.toFixed(0)} ms |`,
    `| the UTIAS export fetched by a load of the page's top | ${page.utias_export_fetched ? '**yes**' : 'no'} |`,
    `| the runs module fetched by a load of the page's top | ${page.runs_module_fetched === undefined ? 'not measured' : page.runs_module_fetched ? '**yes**' : 'no'} |`,
    '',
    `"First widget drawn": from navigation start until the first widget in document order has left`,
    `\`data-state="loading"\` and one of its canvases holds a painted pixel, read in the first animation frame that`,
    `shows it. The package's main module, \`${pkg?.path}\` (\`bash scripts/build-pkg.sh\`: the filter and the four labs, all`,
    `a page needs before anything is asked of it), is ${pkg ? `${pkg.bytes.toLocaleString('en')} bytes, ${pkg.gzip9_bytes.toLocaleString('en')} with \`gzip -9\` (${kb(pkg.gzip9_bytes)}): the target of ≤ 200 kB (200,000 bytes) gzip is ${pkg.gzip9_bytes <= 200000 ? 'met' : '**not met**'}` : 'not measured'}.`,
    ...(runsPkg
      ? [
          `Its runs module, \`${runsPkg.path}\` (the seed pool, the sweeps, the figure table and the UTIAS replay), is`,
          `${runsPkg.bytes.toLocaleString('en')} bytes, ${runsPkg.gzip9_bytes.toLocaleString('en')} with \`gzip -9\` (${kb(runsPkg.gzip9_bytes)}), fetched once when a long run starts or the`,
          `real-data widget comes near the viewport.`,
        ]
      : []),
  ];
  return lines.join('\n');
}

/** Seconds with three significant digits. */
const secs = (v) => (v >= 100 ? `${v.toFixed(0)} s` : v >= 10 ? `${v.toFixed(1)} s` : `${v.toFixed(2)} s`);

/** The page's long runs on 1 and on 2 workers, with the speed-up, the serial fraction and the frame gap (absent before the benchmark measured them). */
/** How much a long run's cells' summed time grows from one worker to two. */
const cellGrowth = (r) => r.workers[2].cell_seconds / r.workers[1].cell_seconds;

function longRunsSection() {
  const lr = longRuns;
  if (!lr) return 'Not measured in this run.\n\n';
  const rounds = lr.rounds ?? 1;
  const spread = (xs) => (xs && xs.length > 1 ? ` (${ratio(Math.min(...xs))}–${ratio(Math.max(...xs))})` : '');
  const rows = lr.runs.map((r) => {
    const [one, two] = [r.workers[1], r.workers[2]];
    const gap = Math.max(one.max_frame_gap_ms, two.max_frame_gap_ms);
    const growth = cellGrowth(r);
    return `| ${r.name} | ${secs(one.seconds)} | ${secs(two.seconds)} | ${ratio(r.speedup_2)} ×${spread(r.speedup_2_rounds)} | ${secs(one.cell_seconds)} → ${secs(two.cell_seconds)} (${ratio(growth)} ×) | ${ratio(2 / growth)} × | ${(100 * r.serial_fraction).toFixed(1)} % | ${ratio(r.speedup_bound_8, 1)} × | ${secs(one.longest_cell_seconds)} | ${gap.toFixed(0)} ms |`;
  });
  const target = 1.7;
  const long = lr.runs.filter((r) => r.workers[1].seconds > 5);
  const missed = long.filter((r) => r.speedup_2 < target);
  const full = lr.runs.find((r) => r.key === 'figures');
  const all = lr.runs.flatMap((r) => Object.values(r.workers));
  const worstGap = Math.max(...all.map((x) => x.max_frame_gap_ms));
  const gapsOver = all.reduce((n, x) => n + (x.frames_over_50ms ?? 0), 0);
  const longTasks = all.reduce((n, x) => n + (x.long_tasks_over_50ms ?? 0), 0);
  const longestTask = Math.max(0, ...all.map((x) => x.longest_task_ms ?? 0));
  // Gaps over the limit in the single runs (each round's) in which the page had no long task.
  const single = lr.runs.flatMap((r) => (r.rounds ?? []).flatMap((x) => Object.values(x)));
  const gapsWithoutTask = single.filter((x) => !x.long_tasks_over_50ms).reduce((n, x) => n + (x.frames_over_50ms ?? 0), 0);
  const list = (xs) => xs.map((r) => `${r.name} ${ratio(r.speedup_2)} ×`).join(', ');
  const loads = lr.load_average;
  const loadText =
    loads.length > 4
      ? `${Math.min(...loads).toFixed(2)}–${Math.max(...loads).toFixed(2)}, ${loads[0].toFixed(2)} at the start and ${loads.at(-1).toFixed(2)} at the end`
      : loads.map((x) => x.toFixed(2)).join(' → ');
  // How far the host's speed drifted: the run over 5 s whose slowest one-worker round
  // took longest against its fastest, with those two times.
  const oneWorker = (r) => r.rounds.map((x) => x[1].seconds);
  const drifted = long
    .filter((r) => r.rounds?.length > 1)
    .map((r) => ({ name: r.name, fastest: Math.min(...oneWorker(r)), slowest: Math.max(...oneWorker(r)) }))
    .reduce((best, d) => (!best || d.slowest / d.fastest > best.slowest / best.fastest ? d : best), null);
  const roundsText =
    rounds > 1
      ? `${rounds} rounds of each, the worker counts taking turns (1, 2 | 2, 1 | …); every figure below is the median
over the rounds, the speed-up the median of each round's 1-worker time over its 2-worker time (their range in
brackets), the frame gap the worst of all rounds`
      : 'once each';
  return `Generated from the \`long_runs\` object (\`node bench/long-runs.mjs\`, run by \`npm run bench\`): each long run of the built
page started by its button in ${lr.browser}, with the element's \`workers\` attribute at 1 and at 2, in the same
browser, each in a fresh context, ${roundsText}; the widgets at their defaults (1-minute load average
${loadText} over the runs). The time is the run's own (\`ekf-run-done\`'s
\`detail.seconds\`: button to result); the pool reports where it went (\`detail.pool\`). The serial fraction s is
the set-up (until the first cell starts in a worker) and the page thread's time in the pool's handlers (merging each
cell's partial result, handing out cells, drawing the partial results) over the one-worker time, and
1 / (s + (1 − s)/8) the speed-up it allows on 8 cores; the longest cell is a bound of its own, since no pool finishes
before its slowest run does. The frame gap is the largest between animation frames on the page while a run was
under way.

| run | 1 worker | 2 workers | speed-up | the cells' summed time, 1 → 2 workers | 2 / that growth | serial fraction | bound on 8 cores | longest cell | largest frame gap |
| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |
${rows.join('\n')}

What bounds the speed-up on two workers here: the same cells take longer in all when two run at once — the column
"the cells' summed time" adds up every cell's time in its worker — so two workers can be at most 2 / (that growth)
times as fast, before any set-up or merging. The measured speed-ups of the runs over 5 s sit within ${ratio(100 * Math.max(...long.map((r) => 1 - (r.speedup_2 * cellGrowth(r)) / 2)), 0)} % of that bound. The cells grow by
as little as ${ratio(Math.min(...lr.runs.map(cellGrowth)))} × and as much as ${ratio(Math.max(...long.map(cellGrowth)))} × among the runs over 5 s. Part of that is the machine:
its two virtual cores slow each other (below), and the host under them is shared, so its speed drifts from minute
to minute${drifted ? ` — over its rounds the ${drifted.name} took from ${secs(drifted.fastest)} to ${secs(drifted.slowest)} on one worker, the same cells` : ''}.
Part was the page: every other thread of the browser — the page's own, which draws the progress, the compositor,
V8's compiler — runs on a core a worker needs. That is why a pool tells the page its progress, and the widgets read
a merge's result and redraw, at most every ${poolProgressMs} ms (\`POOL_PROGRESS_MS\` in \`web/src/pool.ts\`): redrawn after every
cell, the page took most of the second worker's gain on the runs of many small cells. And the cells of a sweep's
next point — the clutter sweep's next rate, a loop-length sweep's next length — which the run throws away if the
sweep stops at this one, go only to a worker that would wait otherwise, with nothing queued behind them (the
merges' \`needed()\` against their \`wanted()\`): handed out like the others, one ahead of each worker's cell, they had the
one-worker figure table compute and discard part of a sweep at every stop of F4's, F5's and F7's sweeps.

Targets on this ${m.cores ?? '?'}-core machine: every run over 5 s on one worker at least ${target} × faster on two —
${missed.length ? `**not met** by ${list(missed)}` : `met (${list(long)})`}; the full figure table at least ${target} × —
${full ? (full.speedup_2 >= target ? `met (${ratio(full.speedup_2)} ×)` : `**not met** (${ratio(full.speedup_2)} ×)`) : 'not measured'};
no frame gap over ${lr.frame_gap_limit_ms} ms while a pool runs — ${worstGap <= lr.frame_gap_limit_ms ? `met (${worstGap.toFixed(1)} ms at most)` : `**not met** (${worstGap.toFixed(1)} ms; ${gapsOver} ${gapsOver === 1 ? 'gap' : 'gaps'} over ${lr.frame_gap_limit_ms} ms in all)`}.
${all.some((x) => x.longest_task_ms !== undefined) ? `The page thread's longest task while a run was under way took ${longestTask.toFixed(0)} ms (a \`longtask\` observer; ${longTasks} over 50 ms in all)${gapsOver ? `; ${gapsWithoutTask} of the ${gapsOver} ${gapsOver === 1 ? 'gap' : 'gaps'} over ${lr.frame_gap_limit_ms} ms came in a run in which the page had no task over 50 ms, time the page was not given a core rather than work of its own` : ''}.\n` : ''}${sharingText()}
`;
}

/** What the machine's cores give each other, from the native half's \`arithmetic_sharing\`. */
function sharingText() {
  const a = nat?.arithmetic_sharing;
  if (!a) return '';
  const slow = a.together_ms / a.alone_ms;
  return `
How independent this machine's cores are, measured in the native half of the same run: the arithmetic floor (g)
at N = 1000 — register arithmetic only, no memory traffic, nothing shared — takes ${ms(a.alone_ms)} on one thread and
${ms(a.together_ms)} on each of ${a.threads} threads running at once, ${ratio(slow)} × as long, so ${a.threads} threads of it run
${ratio(a.threads / slow)} × as fast as one${slow > 1.1 ? ` (the ${a.threads} virtual cores slow each other even on work that shares no memory at
all)` : ''}. How much the cells above slow each other depends on the cells, as their summed times show.
`;
}

/** One frame's association, individual ML against JCBB, in every engine that measured it (absent before the benchmark did). */
function associationSection() {
  const cols = [
    ['Node', w],
    ['Chromium', br],
    ['native', nat],
  ].filter(([, p]) => p?.association?.individual_k2);
  const a = w.association;
  if (!a?.individual_k2 || !nat.association) return '';
  const wasmCols = cols.filter(([, p]) => p !== nat);
  const ns = Object.keys(a.individual_k2).map(Number).sort((x, y) => x - y);
  const ks = Object.keys(a.jcbb_nodes).map((k) => Number(k.slice(1)));
  const lines = [
    `| N | k | ${cols.map(([e]) => `individual, ${e}`).join(' | ')} | ${cols.map(([e]) => `JCBB, ${e}`).join(' | ')} | ${wasmCols.map(([e]) => `JCBB / individual, ${e}: median (minimum)`).join(' | ')} | JCBB nodes |`,
    `| ---: | ---: | ${cols.map(() => '---:').join(' | ')} | ${cols.map(() => '---:').join(' | ')} | ${wasmCols.map(() => '---:').join(' | ')} | ---: |`,
  ];
  for (const n of ns) {
    for (const k of ks) {
      const [ik, jk] = [`individual_k${k}`, `jcbb_k${k}`];
      const rel = wasmCols.map(([, p]) => {
        const x = p.association;
        return `${ratio(x[jk][n] / x[ik][n])} (${ratio(x.min[jk][n] / x.min[ik][n])})`;
      });
      lines.push(
        `| ${n} | ${k} | ${cols.map(([, p]) => ms(p.association[ik][n])).join(' | ')} | ${cols.map(([, p]) => ms(p.association[jk][n])).join(' | ')} | ${rel.join(' | ')} | ${a.jcbb_nodes[`k${k}`][n]} |`,
      );
    }
  }
  return `### One frame's association

\`EkfSlam::pair_features\` (the association alone, nothing folded in) of k bare features
against N landmarks on a 0.5 m grid, after enough dead reckoning that each feature's gate holds several
neighbours (σ_θ ≈ 0.2 rad), by the chapter's individual ML and by JCBB (\`association: 'jcbb'\`), in wasm
under Node${br?.association ? ' and in Chromium' : ''} and natively. Both
linearize every landmark against every feature, k·N innovations, which is most of the time; JCBB then searches
its tree over the individually compatible pairings, the nodes in the last column (the same on every platform:
the same arithmetic). The values are medians over
interleaved rounds, like the tables above; on a shared machine the minima (in parentheses for the ratio, and under
\`association.min\` in the JSON) are the least disturbed samples. Its node cap
(\`jcbbMaxNodes\`, 10000 by default) never bound on the chapter's scenarios: see F5's last row in [the figure
table](../README.md#the-chapters-figures-reproduced) (every JCBB run of F5) and, on real data, [utias.md](utias.md).

${lines.join('\n')}

`;
}

/** The subsection on keeping Σ a covariance, from `update_forms` and `covariance_check`
 *  in every engine that measured them (absent from a bench.json written before they were). */
function invariantSection() {
  if (!w.update_forms || !nat.update_forms || !w.covariance_check || !nat.covariance_check) return '';
  const wasmCols = [
    ['Node', w],
    ['Chromium', br],
  ].filter(([, p]) => p?.update_forms && p?.covariance_check);
  const [n] = Object.keys(w.update_forms);
  const nf = nat.update_forms[n];
  const [cn] = Object.keys(w.covariance_check);
  const nc = nat.covariance_check[cn];
  const forms = (p) => p.update_forms[n];
  const row = (label, key) =>
    `| ${label} | ${wasmCols
      .map(([, p]) => `${ms(forms(p)[key])} | ${ratio(forms(p)[key] / forms(p).probe)} | ${ms(forms(p).min[key])}`)
      .join(' | ')} | ${ms(nf[key])} | ${ratio(nf[key] / nf.probe)} |`;
  const met = (v) => `${ratio(v)} ${v <= 0.9 ? 'met' : '**not met**'}`;
  // The target is read off the size table: its update is this same guarded correction,
  // timed beside the probe of its own size. The probe timed beside the three forms runs
  // several times slower, so ratios to it would flatter.
  const targetText = wasmCols
    .map(([e, p]) => `${e} ${met(p.update[n] / p.probe[n])} (median), ${met(p.min.update[n] / p.min.probe[n])} (minima)`)
    .join('; ');
  const slowerProbe = wasmCols.map(([e, p]) => `${ratio(forms(p).probe / p.probe[n])} × under ${e}`).join(', ');
  // A signed whole percentage ("+2", "−1", "0": no "-0" for a change that rounds away).
  const signed = (v) => {
    const t = ratio(Math.abs(v), 0);
    return t === '0' || t === '—' ? t : `${v < 0 ? '−' : '+'}${t}`;
  };
  const pct = (x) => signed(100 * (x.guarded / x.short - 1));
  const pctMin = (x) => signed(100 * (x.min.guarded / x.min.short - 1));
  const wf = forms(w);
  const seconds = (v) => `${(v / 1000).toFixed(2)} s`;
  const checks = wasmCols
    .map(([e, p]) => {
      const c = p.covariance_check[cn];
      return `**${seconds(c.median)} in wasm under ${e}** (minimum ${seconds(c.min)})`;
    })
    .join(', ');
  return `### Keeping Σ a covariance

One observation update of one known landmark at N = ${n}, three filters built alike and timed in the same run,
interleaved, with the probe (c) of that run for scale:

| correction | ${wasmCols.map(([e]) => `${e} | / probe | ${e}, minimum`).join(' | ')} | native | / probe |
| --- | ${wasmCols.map(() => '---: | ---: | ---:').join(' | ')} | ---: | ---: |
${row('textbook short form Σ − K(ΣHᵀ)ᵀ, no checks (the update before the invariant)', 'short')}
${row('**the filter\'s own choice**: the short form behind its O(n) bounds', 'guarded')}
${row('the Joseph form always: Σ − KQ\'ᵀ − Q\'Kᵀ, Q\' = ΣHᵀ − ½KS (rank 4)', 'joseph')}
${row('(c) probe', 'probe')}

Target: the update ≤ 0.9 × probe at N = ${n} in wasm, read off the size table above ((a)/(c): its update is
this guarded correction, its probe timed beside it): ${targetText}. The probe timed beside the three forms
here is slower than the size table's (${slowerProbe}; three filters' Σ are live beside it, and why the probe
suffers so much more than the forms is not established), so this table's "/ probe" columns compare the forms
with each other, not with the target.

Why this choice. The textbook short form is first-order sensitive to the rounding of the gain K = ΣHᵀS⁻¹, and
once Σ is ill-conditioned (the issue's 10⁸ rad turn: a heading variance of 10¹²) that rounding is large: it
leaves Σ indefinite within a few frames (\`tests/core_invariant.rs\` reproduces it). The Joseph form
(I − KH) Σ (I − KH)ᵀ + KQKᵀ is positive semi-definite for any K and insensitive to K's error to first order, and
it is itself a symmetric low-rank update, so it runs through the same one-pass kernel at twice the arithmetic:
${ratio(wf.joseph / wf.short)} × the short form here in wasm under Node (${ratio(nf.joseph / nf.short)} × natively). Always using it would cost that on every
update and change every result of the chapter in its last bits. The guard changes the update's time by
${pct(wf)} % in wasm under Node (${pct(nf)} % natively; minima: ${pctMin(wf)} %): it computes the new
variances with the kernel's own operations, the gain's condition and the cancellation in S, all O(n), and picks
the short form when its error bound stays below τ/8 — in every scenario of the chapter, whose lab hashes,
figures and UTIAS numbers are therefore unchanged — the Joseph form otherwise, and for a correction so
extreme that even the Joseph form's bound fails, the full check of its result (up to n = 512) or a dropped
observation.

The check itself, \`EkfSlam::check_covariance\` (JS \`checkCovariance()\`, and what \`importState\` runs on a
snapshot's Σ), at N = ${cn}: ${checks} and **${seconds(nc.median)} natively**
(minimum ${seconds(nc.min)}), medians of ${nc.checks}: the n³/6 multiply–adds of a Cholesky factorization over one
packed copy of Σ.

`;
}

const f = w.folding;
const fn = nat.folding;
const loads = [
  `${m.cores ?? '?'} cores, shared with other work: 1-minute load average ${w.runtime?.load_average?.join(' → ') ?? '?'} during the Node half`,
  br ? `${br.runtime?.load_average?.join(' → ') ?? '?'} during the Chromium half` : null,
]
  .filter(Boolean)
  .join(', ');
const section = `${BEGIN}

Generated by \`node scripts/readme-performance.mjs\` from [\`docs/bench.json\`](bench.json), which
\`npm run bench\` (\`bash scripts/bench.sh\`) writes: the benchmark of \`bench/workload.rs\`, compiled once
natively (\`examples/bench_native.rs\`, x86_64 baseline SSE2) and once to wasm32 with SIMD128
(\`wasm-pack --release\`), the wasm run under Node ${m.node ?? '?'} and in headless ${m.browser ?? 'Chromium (not measured)'}
(Debian's, through playwright-core; the page is cross-origin isolated, so its clock ticks in 5 µs), each in one
process on ${m.cpu ?? 'this machine'} (${loads}), ${m.date ?? ''}. The wasm side
is driven by \`bench/driver.mjs\`, the same module under Node and in the browser. Each value is the median over
interleaved rounds of the time per operation (${m.method ? m.method.replace(/^median over interleaved rounds of the per-operation time; /, '') : ''}).

- **(a) update**: one observation of one known landmark through \`EkfSlam::observe\` (validation, gain, mean,
  and the one-pass packed downdate of the lower triangle);
- **(b) textbook**: the same update written with nalgebra's \`DMatrix\` as the textbook does: dense 2×n H,
  \`Σ -= K (ΣHᵀ)ᵀ\` through an n×n temporary, then a symmetrize pass;
- **(c) probe**: one read-modify-write pass over the n² f64 of a dense Σ — the memory-bandwidth yardstick
  (an update that touches one triangle can go down to about 0.5 of it);
- **(d) predict**, **(e) birth** (one landmark appended, the buffer already grown), **(f) step**: predict +
  4 observations, stacked into one update (joint) or folded one by one (sequential);
- **(g) rank-8 floor**: the arithmetic alone of the joint step's rank-8 downdate — 8 multiplies and 8
  subtracts per stored entry of the triangle, as two-lane f64 operations on values held in registers, no
  memory traffic: the time below which no FMA-free two-lane kernel can apply four stacked observations;
- **(h) js_packed**: the same update as (a) in the best plain JavaScript we could write
  (\`bench/js/packed.mjs\`): Σ as its packed lower triangle in one \`Float64Array\`, ΣHᵀ gathered from the five
  columns in one walk down the rows, the downdate one fused pass eight rows at a time (each load of ΣHᵀ serves
  eight rows; the fastest of the variants \`node bench/js/packed-variants.mjs\` times), no allocation per update;
- **(i) js_textbook**: the chapter's listing ported line for line to JavaScript (\`bench/js/textbook.mjs\`):
  dense n×n Σ in a \`Float64Array\`, ΣHᵀ from five columns, the n×n temporary K(ΣHᵀ)ᵀ and the symmetrize pass,
  allocating its temporaries per update as the listing does.

(h) and (i) start from the workload's Σ, observe the same landmarks in the same stride as (a), and are timed
in the same rounds, in the same process, as (a). Before timing, one update of each from the same state is
checked against the wasm result: the largest relative error (max-norm, over μ and over Σ, every N) is
${checkText} (tolerance ${sci(w.js_check?.tolerance ?? 1e-9)}), so the comparison is of the same arithmetic.

### wasm against JavaScript

${peerTable()}

### wasm (Node)

${kernelTable(w)}

### wasm (${br ? br.runtime?.browser ?? 'Chromium' : 'Chromium, not measured'})

${br ? kernelTable(br) : 'Not measured in this run.'}

### native

${kernelTable(nat)}

### Targets

The targets on the medians of the same run, in each engine (the minima over the same rounds beside them: the
samples least disturbed by other work on the shared machine; \`"min"\` in the JSON). "wasm within 1.3 × native"
compares each engine's (a) with the native (a).

${targetHead}
${targetRule}
${targetRows}

Why the joint step is judged against (g) and not against one probe pass, although it sweeps Σ once: stacking 4
observations makes it a rank-8 update, 8 multiplies and 8 adds per stored entry against one subtract per entry
for the probe, so at two f64 lanes (SIMD128, and SSE2 natively) the sweep is bound by arithmetic rather than by
memory. At N = ${at} the arithmetic alone (g) takes ${ms(w.floor_rank8[at])} under Node, ${ratio(w.floor_rank8[at] / w.probe[at])} × probe, and the
joint step ${ratio(w.step_joint[at] / w.floor_rank8[at])} × (g): its whole sweep, its O(N) gain and its ΣHᵀ run at ${(100 * w.floor_rank8[at] / w.step_joint[at]).toFixed(0)} % of the
core's peak for this instruction mix. A fused multiply–add would halve the floor, but wasm has no deterministic
one (relaxed SIMD's \`madd\` may or may not fuse), and the filter must give the same bits natively and in wasm.

${jointStepBound()}
Why JavaScript cannot follow (a) down: JavaScript has no SIMD, so (h) does each entry's 2 multiplies and
2 adds one lane at a time with a bounds check per load and store; at N = ${at} it spends
${((1e6 * w.js_packed?.[at]) / ((((3 + 2 * at) * (4 + 2 * at)) / 2))).toFixed(2)} ns per stored entry under Node, (a) ${((1e6 * w.update[at]) / ((((3 + 2 * at) * (4 + 2 * at)) / 2))).toFixed(2)} ns.${ceilingText()} The machine is shared: under load the
memory-bound probe slows more than the arithmetic-bound kernels, which flatters (a)/(c).

### The page

${pageSection()}

### The long runs on 1 and 2 workers

${longRunsSection()}${associationSection()}### Memory at N = 2000

Peak memory of the filter alone (grow a map to 2000 landmarks with the default \`max_landmarks\`, then update,
predict and step, once per update mode): **wasm ${mb(w.peak_memory_bytes['2000'])}** (\`memory.buffer.byteLength\`
after the phase, of which ${mb(w.memory_at_start_bytes)} is the module's own data and stack before the phase), **native ${mb(nat.peak_memory_bytes['2000'])}**
(a counting global allocator; a reallocation counts old and new block together). Σ itself is
${mb(w.sigma_bytes['2000'])} (the packed triangle); the only other O(N²) moment is the reallocation that grows it,
which holds the old buffer while it copies. Growth is geometric and capped at \`max_landmarks\`, so the final
buffer is exactly Σ's size. A frame naming more new landmark ids than the cap leaves room for is refused before
anything is allocated; a bare feature that would be born into a full map is skipped (\`Event::MapFull\`).

${invariantSection()}### Joint versus sequential folding

One frame of ${f.observations} observations of a ${f.landmarks}-landmark map after 20 steps of dead reckoning (prior pose
σ = ${f.prior_pose_sd[0].toFixed(3)} m, ${f.prior_pose_sd[1].toFixed(3)} m, ${f.prior_pose_sd[2].toFixed(4)} rad), each
measurement about 1σ off; the frame moves μ by up to ${f.update_size.toFixed(3)}.

| joint update against | max \\|Δμ\\| | max \\|ΔΣ\\| |
| --- | ---: | ---: |
| sequential, Jacobians held at the frame's prior (linear KF) | ${sci(f.fixed_mean)} | ${sci(f.fixed_cov)} |
| sequential, re-linearized after each observation (\`UpdateMode::Sequential\`) | ${sci(f.relinearized_mean)} | ${sci(f.relinearized_cov)} |

The first row is rounding: the stacked update is the sequential one when the linearization point is the same
(\`tests/perf_kernels.rs\` holds it to 10<sup>−10</sup>). The second row is what the joint update gives up —
re-linearizing after each observation — and it is ${(f.relinearized_mean / f.update_size * 100).toFixed(3)} % of the
frame's own correction.

Determinism: a checksum of μ and Σ after that frame is \`${f.checksum}\` under Node${br ? `, \`${br.folding.checksum}\` in Chromium` : ''} and \`${fn.checksum}\` natively
(${[f, br?.folding].filter(Boolean).every((x) => x.checksum === fn.checksum) ? 'bit-identical' : '**they differ**'}).
${END}`;

const a = readme.indexOf(BEGIN);
const b = readme.indexOf(END);
if (a < 0 || b < a) throw new Error('docs/performance.md has no performance markers');
const next = readme.slice(0, a) + section + readme.slice(b + END.length);
if (process.argv.includes('--check')) {
  if (next !== readme) {
    console.error('docs/performance.md is stale: run node scripts/readme-performance.mjs');
    process.exit(1);
  }
} else if (next !== readme) {
  writeFileSync(readmePath, next);
  console.error('docs/performance.md: regenerated from docs/bench.json');
}
