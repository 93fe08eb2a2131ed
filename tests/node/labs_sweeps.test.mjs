// The exercises' long computations and the figure table from the built package: their
// shapes, that they advance in chunks to progress 1, that the same config gives the same
// numbers however it is chunked, the defaults the widgets start from, and that the quick
// figure table says it is quick while its full-size rows are the README's (the native
// numbers, so wasm and native agree).
import test from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { slam, runs, thrown, repoUrl } from './load.mjs';

const { SeedPool, LoopLengthSweep, GateSweep, ClutterSweep, FigureTable } = runs;
const { NeesLab, LoopLab, PoisonedWeb, EkfSlam, defaultLoopSeed, runDefaults, lastThirdStart, chi2Quantile, gateProbability } = slam;

/** Advances `runner` with a fixed budget until progress 1, checking the progress never
 * falls and reaches 1 exactly when the runner says it is done; returns the calls. */
function drive(runner, budget) {
  let last = 0;
  let calls = 0;
  while (last < 1) {
    const p = runner.advance(budget);
    assert.ok(p >= last && p <= 1, `progress ${last} → ${p}`);
    assert.equal(p, runner.progress);
    assert.equal(runner.isDone, p === 1);
    last = p;
    calls++;
    assert.ok(calls < 1e6, 'advance must make progress');
  }
  return calls;
}

const spreadKeys = ['max', 'mean', 'median', 'min', 'q1', 'q3', 'values'];

function assertSpread(s, n) {
  assert.deepEqual(Object.keys(s).sort(), spreadKeys);
  assert.equal(s.values.length, n);
  assert.ok(s.min <= s.q1 && s.q1 <= s.median && s.median <= s.q3 && s.q3 <= s.max, JSON.stringify(s));
  assert.ok(Math.abs(s.mean - s.values.reduce((a, b) => a + b, 0) / n) < 1e-12);
}

test('defaultLoopSeed is the LoopLab default and shows the chapter\'s numbers after one lap', () => {
  const seed = defaultLoopSeed();
  assert.ok(Number.isInteger(seed) && seed >= 1);
  const a = new LoopLab();
  const b = new LoopLab({ seed });
  const lap = a.world().stepsPerLap;
  const sa = a.step(lap);
  b.step(lap);
  assert.equal(a.stateHash(), b.stateHash(), 'no seed means the default seed');
  const ablated = new LoopLab({ seed, diagonalOnly: true });
  const sb = ablated.step(lap);
  const c = slam.chapterNumbers();
  // Each number in the chapter's range or, where the calibrated world misses the range, on
  // its lesson's floor (which holds the range).
  const inside = (p, x) => p.floorLo <= x && x <= p.floorHi;
  assert.ok(c.honest.ratio.floorLo <= c.honest.ratio.lo && c.honest.ratio.hi <= c.honest.ratio.floorHi);
  assert.equal(lap, c.lapSteps.chapter, 'a lap is the chapter\'s');
  for (const [s, p] of [
    [sa, c.honest],
    [sb, c.ablated],
  ]) {
    assert.ok(inside(p.claimedSigmaM, s.claimedMapSigmaM), `claimed ${s.claimedMapSigmaM}`);
    assert.ok(inside(p.mapRmseM, s.mapRmseM), `RMSE ${s.mapRmseM}`);
    assert.ok(inside(p.ratio, s.mapRmseM / s.claimedMapSigmaM), 'ratio');
  }
  for (const l of [a, b, ablated]) l.free();
});

test('runDefaults: the runs module\'s own defaults, the chapter\'s gate and F5\'s gates, from the main module alone', () => {
  const d = runDefaults();
  const pool = new SeedPool();
  assert.deepEqual(d.seedPool, { seeds: pool.result().seedsTotal, laps: pool.result().laps });
  const sweep = new LoopLengthSweep();
  assert.deepEqual(d.loopLengthSweep, { runs: sweep.result().runs, batches: sweep.result().batches });
  const web = new PoisonedWeb();
  // The chapter prints γ_gate to two decimals; the poisoned web's default is the exact quantile.
  assert.equal(d.chapterGate, Number(web.snapshot().gate.toFixed(2)), "the poisoned web's default gate, as the chapter prints it");
  const gates = readmeRows().rows.find((r) => r.figure === 'F5').quantity.match(/gates ([\d., ]+)$/)[1].split(', ').map(Number);
  assert.deepEqual(d.gatePresets, gates, "the README's F5 gates, smallest first");
  assert.ok(d.gatePresets.includes(d.chapterGate));
  assert.ok(Number.isInteger(d.gateSweep.seeds) && d.gateSweep.seeds > 0);
  for (const x of [pool, sweep, web]) x.free();
});

test('chi2Quantile and gateProbability are the filter\'s: its gate is the quantile of its gate probability', () => {
  const f = new EkfSlam();
  const c = f.config();
  assert.equal(chi2Quantile(2, c.gateProbability), f.gate);
  assert.equal(chi2Quantile(2, c.newProbability), f.newThreshold);
  f.free();
  for (const p of [0.5, 0.95, 0.99, 0.9999]) assert.ok(Math.abs(gateProbability(chi2Quantile(2, p)) - p) < 1e-14, String(p));
  assert.ok(chi2Quantile(3, 0.95) > chi2Quantile(2, 0.95), 'more degrees of freedom, a wider quantile');
  assert.ok(Number.isNaN(chi2Quantile(0, 0.5)) && Number.isNaN(chi2Quantile(2, 1.5)));
});

test('lastThirdStart is where the NEES lab\'s last third begins', () => {
  const lab = new NeesLab({ runs: 2, laps: 0.05 });
  while (lab.advance(100000) < 1);
  const mean = lab.meanNees();
  const n = mean.length;
  const s = lab.snapshot();
  const third = mean.slice(lastThirdStart(n) - 1);
  assert.equal(third.length, Math.floor(n / 3));
  const m = third.reduce((a, b) => a + b, 0) / third.length;
  assert.ok(Math.abs(m - s.lastThirdMean) <= 1e-12 * Math.abs(m), `${m} vs ${s.lastThirdMean}`);
  assert.equal(lastThirdStart(2), 3, 'under three steps the last third is empty');
  lab.free();
});

test('SeedPool: per-seed laps and pooled ratios, in chunks or seed by seed', () => {
  const config = { firstSeed: 2, seeds: 3, laps: 2 };
  const pool = new SeedPool(config);
  assert.equal(pool.progress, 0);
  assert.deepEqual(pool.result().pooled, [], 'nothing pooled before the first seed');
  assert.ok(drive(pool, 300) > 10);
  const r = pool.result();
  assert.deepEqual(Object.keys(r).sort(), ['laps', 'perSeed', 'pooled', 'seedsTotal', 'stepsPerLap']);
  assert.deepEqual(r.perSeed.map((s) => s.seed), [2, 3, 4]);
  assert.equal(r.pooled.length, 2);
  for (const s of r.perSeed) {
    assert.deepEqual(s.laps.map((l) => [l.lap, l.step]), [[1, r.stepsPerLap], [2, 2 * r.stepsPerLap]]);
    for (const l of s.laps) {
      for (const c of [l.honest, l.ablated]) {
        assert.deepEqual(Object.keys(c).sort(), ['claimedSigmaM', 'mapRmseM', 'ratio']);
        assert.equal(c.ratio, c.mapRmseM / c.claimedSigmaM);
      }
    }
  }
  // The seed's first lap is the loop lab's, at the lap's end.
  const lab = new LoopLab({ seed: 3 });
  const s = lab.step(r.stepsPerLap);
  assert.equal(r.perSeed[1].laps[0].honest.claimedSigmaM, s.claimedMapSigmaM);
  assert.equal(r.perSeed[1].laps[0].honest.mapRmseM, s.mapRmseM);
  lab.free();
  // Pooled: RMS over the seeds.
  const rms = (v) => Math.sqrt(v.reduce((a, x) => a + x * x, 0) / v.length);
  const p1 = r.pooled[0];
  assert.equal(p1.seeds, 3);
  assert.ok(Math.abs(p1.ablated.mapRmseM - rms(r.perSeed.map((x) => x.laps[0].ablated.mapRmseM))) < 1e-15);
  // Seed by seed, the same numbers.
  const again = new SeedPool(config);
  for (let k = 1; k <= 3; k++) {
    again.stepSeed();
    assert.equal(again.seedsDone, k);
  }
  assert.ok(again.isDone);
  assert.deepEqual(again.result(), r);
  pool.free();
  again.free();
  assert.match(thrown(() => new SeedPool({ seeds: 0 })).message, /invalid config field `seeds`/);
  assert.match(thrown(() => new SeedPool({ seed: 1 })).message, /unknown field `seed`/);
});

test('NeesLab: the band of M runs, runs for half the width, and the readouts', () => {
  const [lo, hi] = NeesLab.meanBand(40);
  assert.ok(Math.abs(lo - 2.289) < 1e-3 && Math.abs(hi - 3.805) < 1e-3);
  const m = NeesLab.runsForBandFraction(40);
  const width = (k) => {
    const [a, b] = NeesLab.meanBand(k);
    return b - a;
  };
  assert.ok(width(m) <= 0.5 * width(40) && width(m - 1) > 0.5 * width(40), `${m}`);
  assert.equal(NeesLab.runsForBandFraction(40, 0.95, 1), 40);
  assert.match(thrown(() => NeesLab.runsForBandFraction(40, 0.95, 0)).message, /invalid config field `fraction`/);
  assert.match(thrown(() => NeesLab.meanBand(0)).message, /invalid config field `runs`/);
  const lab = new NeesLab({ runs: 160, laps: 0.05, seed: 1 });
  lab.advance(1e9);
  const s = lab.snapshot();
  assert.deepEqual(Array.from(lab.band()), Array.from(NeesLab.meanBand(160)));
  assert.equal(s.runsForHalfBand, NeesLab.runsForBandFraction(160));
  const mean = lab.meanNees();
  const n = mean.length;
  const third = mean.subarray(n - Math.floor(n / 3));
  assert.ok(Math.abs(s.lastThirdMean - third.reduce((a, b) => a + b, 0) / third.length) < 1e-12);
  assert.ok(Math.abs(s.overallMean - mean.reduce((a, b) => a + b, 0) / n) < 1e-12);
  const inside = (v) => v >= s.band[0] && v <= s.band[1];
  let lastInside;
  mean.forEach((v, i) => inside(v) && (lastInside = i + 1));
  assert.equal(s.lastInsideStep, lastInside);
  assert.equal(s.staysOut, third.every((v) => !inside(v)));
  for (const k of ['singleInsideFraction', 'singleInsideMeanBand']) assert.ok(s[k] >= 0 && s[k] <= 1, k);
  lab.free();
});

test('LoopLengthSweep: points per loop length, the F4 rule, the same numbers in any chunks', () => {
  const config = { fromM: 4, toM: 28, stepM: 12, runs: 8, laps: 1.5, batches: 3 };
  const a = new LoopLengthSweep(config);
  drive(a, 7919);
  const r = a.result();
  assert.deepEqual(r.points.map((p) => p.loopLengthM), [4, 16, 28]);
  assert.deepEqual(Array.from(r.band), Array.from(NeesLab.meanBand(8)));
  for (const p of r.points) {
    assert.deepEqual(p.seeds, [1, 2, 3]);
    assertSpread(p.lastThirdMean, 3);
    assertSpread(p.insideFraction, 3);
    assert.equal(p.staysOutFraction, p.staysOut / 3);
  }
  assert.equal(r.shortestByBatch.length, 3);
  // One batch of the sweep is the NeesLab run on its own.
  const lab = new NeesLab({ straightLengthM: 16, runs: 8, laps: 1.5, seed: 2 });
  lab.advance(1e9);
  assert.equal(r.points[1].lastThirdMean.values[1], lab.snapshot().lastThirdMean);
  lab.free();
  const b = new LoopLengthSweep(config);
  drive(b, 100003);
  assert.deepEqual(b.result(), r);
  a.free();
  b.free();
  assert.match(thrown(() => new LoopLengthSweep({ fromM: 10, toM: 4 })).message, /invalid config field `sweep`/);
  assert.match(thrown(() => new LoopLengthSweep({ stop: 'sometimes' })).message, /config field `stop`/);
});

test('GateSweep: {gate: {duplicates, wrong}} over seeds from a base config', () => {
  const config = { gates: [3, 20], seeds: 3, laps: 1, base: { metric: 'mahalanobis' } };
  const a = new GateSweep(config);
  drive(a, 1000);
  const r = a.result();
  assert.deepEqual(Object.keys(r).sort(), ['beacons', 'laps', 'points', 'seeds', 'steps']);
  assert.deepEqual(r.points.map((p) => p.gate), [3, 20]);
  for (const p of r.points) {
    assert.deepEqual(Object.keys(p).sort(), ['duplicates', 'falseLandmarks', 'gate', 'landmarks', 'unmappedBeacons', 'wrong']);
    for (const k of ['duplicates', 'wrong', 'falseLandmarks', 'unmappedBeacons', 'landmarks']) assertSpread(p[k], 3);
  }
  // Each value is the web's own, with the base's fields and no clutter by default.
  const web = new slam.PoisonedWeb({ seed: 2, gate: 20, clutterRate: 0, metric: 'mahalanobis' });
  const s = web.step(r.steps);
  assert.equal(r.points[1].wrong.values[1], s.wrongAssociations);
  assert.equal(r.points[1].duplicates.values[1], s.duplicates);
  assert.equal(r.points[1].unmappedBeacons.values[1], s.unmappedBeacons);
  assert.equal(r.points[1].landmarks.values[1], s.landmarkCount);
  assert.equal(r.beacons, web.world().beacons.length);
  web.free();
  const b = new GateSweep(config);
  drive(b, 37);
  assert.deepEqual(b.result(), r);
  a.free();
  b.free();
  assert.match(thrown(() => new GateSweep({ base: { gate: 5 } })).message, /config.base field `gate`: the sweep sets it/);
  assert.match(thrown(() => new GateSweep({ base: { sigmaRR: 1 } })).message, /config.base: unknown field `sigmaRR`/);
  assert.match(thrown(() => new GateSweep({ gates: [] })).message, /invalid config field `gates`/);
});

test('ClutterSweep: {clutter: {with, without}} and where the list stops helping', () => {
  const config = { rates: [0, 1, 16], seeds: 2, steps: 200 };
  const a = new ClutterSweep(config);
  drive(a, 500);
  const r = a.result();
  assert.deepEqual(Object.keys(r).sort(), ['helpsFactor', 'listStopsHelpingAt', 'points', 'seeds', 'steps', 'withBelowWithout']);
  for (const p of r.points) {
    assert.deepEqual(Object.keys(p).sort(), ['clutterRate', 'reduction', 'with', 'without']);
    assertSpread(p.with, 2);
    assertSpread(p.without, 2);
  }
  assert.ok(Number.isNaN(r.points[0].reduction), 'no clutter: 0 / 0');
  // The rule, read back off the points.
  const first = r.points.find((p) => p.clutterRate > 0 && p.without.mean < r.helpsFactor * p.with.mean);
  assert.equal(r.listStopsHelpingAt, first?.clutterRate);
  assert.equal(r.withBelowWithout, r.points.filter((p) => p.clutterRate > 0).every((p) => p.with.mean < p.without.mean));
  const b = new ClutterSweep(config);
  drive(b, 50);
  assert.equal(JSON.stringify(b.result()), JSON.stringify(r));
  a.free();
  b.free();
  assert.match(thrown(() => new ClutterSweep({ base: { clutterRate: 2 } })).message, /config.base field `clutterRate`/);
  assert.match(thrown(() => new ClutterSweep({ steps: 0 })).message, /invalid config field `steps`/);
});

/** The README's figure table: one { figure, quantity, ours, target, pass } per row. */
function readmeRows() {
  const text = readFileSync(new URL('README.md', repoUrl), 'utf8');
  const section = text.slice(text.indexOf('<!-- BEGIN figures -->'), text.indexOf('<!-- END figures -->'));
  const passed = section.match(/\*\*(\d+) of (\d+) rows pass\.\*\*/);
  const rows = section
    .split('\n')
    .filter((l) => /^\| F\d /.test(l))
    .map((l) => {
      const c = l.slice(2, -2).split(' | ');
      return { figure: c[0], quantity: c[1], chapter: c[2], ours: c[3], target: c[4], pass: c[5] === 'pass' };
    });
  return { rows, passed: Number(passed[1]), total: Number(passed[2]) };
}

test('FigureTable: rows figure by figure; the quick setting says so, its full-size rows are the README\'s', () => {
  const readme = readmeRows();
  const quick = new FigureTable({ quick: true });
  assert.equal(quick.isQuick, true);
  assert.deepEqual(quick.rows(), []);
  let last = 0;
  let budget = 20000;
  const current = new Set();
  while (!quick.isDone) {
    const p = quick.advance(budget);
    assert.ok(p >= last && p <= 1);
    last = p;
    for (const r of quick.rows()) assert.ok(quick.figuresDone().includes(r.figure));
    if (!quick.isDone) {
      current.add(quick.currentFigure);
      assert.ok(!quick.figuresDone().includes(quick.currentFigure));
      assert.ok(quick.figureProgress >= 0 && quick.figureProgress < 1);
    }
  }
  assert.equal(last, 1);
  assert.equal(quick.currentFigure, undefined);
  assert.equal(quick.figureProgress, 1);
  assert.ok(current.has('F4') && current.has('F5') && current.has('F7'), [...current].join());
  const rows = quick.rows();
  assert.equal(quick.rowsTotal, rows.length);
  assert.equal(quick.rowsPassed, rows.filter((r) => r.pass).length);
  assert.deepEqual(quick.figuresDone(), ['F1', 'F2', 'F3', 'F4', 'F5', 'F6', 'F7']);
  assert.equal(rows.length, readme.rows.length);
  for (const [i, r] of rows.entries()) {
    assert.deepEqual(Object.keys(r).sort(), ['chapter', 'figure', 'ours', 'pass', 'quantity', 'quick', 'target']);
    assert.equal(r.quick, true);
    assert.equal(r.figure, readme.rows[i].figure);
  }
  // F1–F3 and F6 run at the README's sizes in the quick setting too: wasm gives the
  // native numbers the README prints.
  const full = rows.filter((r) => ['F1', 'F2', 'F3', 'F6'].includes(r.figure));
  assert.equal(full.length, 12);
  for (const r of full) {
    const want = readme.rows.find((x) => x.quantity === r.quantity.replaceAll('|', '\\|'));
    assert.ok(want, r.quantity);
    assert.equal(r.ours, want.ours, r.quantity);
    assert.equal(r.target, want.target);
    assert.equal(r.pass, want.pass);
  }
  const json = JSON.parse(quick.toJson());
  assert.equal(json.rows.length, rows.length);
  assert.equal(json.F1.seeds, 20);
  assert.equal(json.F4.setup.batches, 5, 'the quick setting runs fewer batches');
  quick.free();
  // The full table starts the same way, without the quick flag.
  const table = new FigureTable();
  assert.equal(table.isQuick, false);
  assert.equal(table.toJson(), undefined, 'no JSON before the end');
  while (!table.figuresDone().includes('F3')) table.advance(5000);
  const first = table.rows();
  assert.ok(first.length >= 7 && first.every((r) => r.quick === false));
  assert.deepEqual(first.map((r) => r.ours), readme.rows.slice(0, first.length).map((r) => r.ours));
  assert.ok(table.progress > 0 && table.progress < 1);
  table.free();
  assert.match(thrown(() => new FigureTable({ fast: true })).message, /unknown field `fast`/);
});

test('chapterNumbers() is what the figure table\'s F1 rows print beside ours and check ours against', () => {
  const c = slam.chapterNumbers();
  const table = new FigureTable({ quick: true });
  while (!table.figuresDone().includes('F1')) table.advance(20000);
  const rows = table.rows().filter((r) => r.figure === 'F1');
  table.free();
  const bounds = (lo, hi, d) => (Number.isFinite(hi) ? `[${lo.toFixed(d)}, ${hi.toFixed(d)}]` : `≥ ${lo.toFixed(d)}`);
  // The chapter's range, then the lesson's floor where it has a weaker one.
  const range = (p) =>
    p.floorLo === p.lo && p.floorHi === p.hi
      ? bounds(p.lo, p.hi, p.digits)
      : `${bounds(p.lo, p.hi, p.digits)}, else the lesson's floor ${bounds(p.floorLo, p.floorHi, p.digits)} (${p.lesson})`;
  const printed = [
    ['one lap (frames)', c.lapSteps],
    ['honest claimed map σ after one lap (m)', c.honest.claimedSigmaM],
    ['honest map RMSE after one lap (m)', c.honest.mapRmseM],
    ['honest map RMSE / claimed σ', c.honest.ratio],
    ['diagonal-only claimed map σ after one lap (m)', c.ablated.claimedSigmaM],
    ['diagonal-only map RMSE after one lap (m)', c.ablated.mapRmseM],
    ['diagonal-only map RMSE / claimed σ', c.ablated.ratio],
  ];
  assert.deepEqual(rows.map((r) => r.quantity), printed.map(([q]) => q));
  for (const [quantity, p] of printed) {
    const r = rows.find((x) => x.quantity === quantity);
    assert.equal(r.target, range(p), quantity);
    assert.ok(r.chapter.startsWith(String(p.chapter)) || r.chapter.endsWith(p.chapter.toFixed(p.digits)), `${quantity}: ${r.chapter}`);
  }
  // The ratios are the chapter's error over its claim.
  assert.equal(c.honest.ratio.chapter, c.honest.mapRmseM.chapter / c.honest.claimedSigmaM.chapter);
  assert.equal(c.ablated.ratio.chapter, c.ablated.mapRmseM.chapter / c.ablated.claimedSigmaM.chapter);
});

const tsc = fileURLToPath(new URL('node_modules/.bin/tsc', repoUrl));

test('a strict TypeScript worker type-checks against the sweeps and the figure table', { skip: !existsSync(tsc) && 'no tsc' }, (t) => {
  const dir = mkdtempSync(join(tmpdir(), 'ekf-slam-sweeps-ts-'));
  t.after(() => rmSync(dir, { recursive: true, force: true }));
  symlinkSync(fileURLToPath(new URL('pkg/', repoUrl)), join(dir, 'pkg'));
  writeFileSync(
    join(dir, 'worker.ts'),
    `import init, { NeesLab, defaultLoopSeed, type NeesSnapshot } from './pkg/ekf_slam.js';
import initRuns, { SeedPool, LoopLengthSweep, GateSweep, ClutterSweep, FigureTable,
  type SeedPoolResult, type LoopLengthSweepResult, type GateSweepResult, type ClutterSweepResult, type FigureRow,
  type Spread } from './pkg/runs/ekf_slam_runs.js';
await init();
await initRuns();
const seed: number = defaultLoopSeed();
const pool = new SeedPool({ seeds: 20, laps: 2, straightLengthM: 14 });
while (pool.advance(2000) < 1) { /* post pool.progress */ }
const r: SeedPoolResult = pool.result();
const ratio: number = r.pooled[0].honest.ratio + r.perSeed[0].laps[1].ablated.claimedSigmaM + pool.seedsDone + seed;
const sweep = new LoopLengthSweep({ fromM: 2, toM: 30, stepM: 2, batches: 9, stop: 'never' });
const s: LoopLengthSweepResult = sweep.result();
const leaving: number | undefined = s.shortestLeavingLoopM ?? s.medianLeavingLoopM;
const spread: Spread = s.points[0].lastThirdMean;
const gates = new GateSweep({ base: { clutterRate: 0, metric: 'likelihood' }, gates: [3, 5.99, 9.21, 20], seeds: 10 });
const g: GateSweepResult = gates.result();
const byGate = Object.fromEntries(g.points.map((p) => [p.gate, { duplicates: p.duplicates, wrong: p.wrong }]));
const clutter = new ClutterSweep({ seeds: 10, stopWhenListStopsHelping: false });
const c: ClutterSweepResult = clutter.result();
const byRate = Object.fromEntries(c.points.map((p) => [p.clutterRate, { with: p.with, without: p.without }]));
const stops: number | undefined = c.listStopsHelpingAt;
const table = new FigureTable({ quick: true });
table.advance(10000, () => performance.now());
const rows: FigureRow[] = table.rows();
const passed: string = \`\${table.rowsPassed} of \${table.rowsTotal}\${rows[0]?.quick ? ' (quick)' : ''}\`;
const json: string | undefined = table.toJson();
const half: number = NeesLab.runsForBandFraction(40, 0.95, 0.5) + NeesLab.meanBand(160)[1];
const snap: NeesSnapshot = new NeesLab({ runs: 160 }).snapshot();
const out: number | undefined = snap.lastInsideStep;
const stays: boolean = snap.staysOut;
// @ts-expect-error: the gate sweep sets each run's gate itself
new GateSweep({ base: { gate: 5 } });
// @ts-expect-error: the clutter sweep sets each run's clutter rate itself
new ClutterSweep({ base: { clutterRate: 1 } });
// @ts-expect-error: no such stop
new LoopLengthSweep({ stop: 'sometimes' });
void ratio; void leaving; void spread; void byGate; void byRate; void stops; void passed; void json; void half; void out; void stays;
`,
  );
  try {
    execFileSync(
      tsc,
      ['--noEmit', '--strict', '--target', 'es2022', '--module', 'es2022', '--moduleResolution', 'bundler', '--lib', 'es2022,dom,esnext.disposable', 'worker.ts'],
      { cwd: dir, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] },
    );
  } catch (e) {
    assert.fail(`tsc: ${e.stdout}${e.stderr}`);
  }
});
