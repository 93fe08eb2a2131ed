// The long runs split across workers through the package's bindings, in Chromium: for K =
// 1, 2 and 3, each runner's `…Share` classes run shard k of K of its cells (advanced in
// chunks, as a pool worker does), their partial results cross to the page as plain objects
// (structured clones, as a worker's message carries them) and the runner's `…Merge`
// takes them in reverse order; its result is the one-worker class's, as JSON, exactly.
// The configs are small but reach the rules that decide as they go (a loop-length
// sweep's skipped batches, the clutter sweep's stop), so the shards run cells the merge
// drops. The figure table is split the same way through its widget (figures.test.mjs).
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { cpSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { launch, outDir, root, staticServer, watchedPage } from './harness.mjs';

let browser;
let server;
let dir;
let w;

before(async () => {
  dir = mkdtempSync(join(outDir, 'tmp', 'ekf-shares-'));
  cpSync(`${root}pkg`, join(dir, 'pkg'), { recursive: true });
  writeFileSync(join(dir, 'index.html'), '<!doctype html><link rel="icon" href="data:,"><title>shares</title><body></body>');
  server = await staticServer(dir);
  browser = await launch();
  w = await watchedPage(browser, { viewport: { width: 800, height: 600 } });
  await w.page.goto(server.url);
});

after(async () => {
  await browser?.close();
  await server?.close();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

/** Runs `runner` of module `mod` whole and in K shards for every K of `ks`, in the page;
 * returns per K whether the merge is done and its JSON, with the one-worker JSON. */
const split = (mod, runner, config, ks) =>
  w.page.evaluate(
    async ([mod, runner, config, ks]) => {
      const m = await import(`./pkg/${mod}`);
      await m.default();
      const drive = (x) => {
        while (!x.isDone) x.advance(777);
      };
      const json = (r) => JSON.stringify(r, (_, v) => (ArrayBuffer.isView(v) ? Array.from(v) : v));
      let one;
      if (runner === 'NeesMonteCarlo') {
        // The NEES lab itself, its runs in lockstep: the chart's Monte Carlo before pools.
        // (the lab is the main module's; its shares are the runs module's, with the other long runs)
        const main = await import('./pkg/ekf_slam.js');
        await main.default();
        const lab = new main.NeesLab(config);
        lab.step(1e9);
        one = json({ meanNees: lab.meanNees(), singleRunNees: lab.singleRunNees(), snapshot: lab.snapshot() });
        lab.free();
      } else {
        const whole = new m[runner](config);
        drive(whole);
        one = json(whole.result());
        whole.free();
      }
      const out = [];
      for (const of of ks) {
        const partials = [];
        for (let k = 0; k < of; k++) {
          const s = new m[`${runner}Share`](config, { shard: { k, of } });
          drive(s);
          partials.push(structuredClone(s.result()));
          s.free();
        }
        const merge = new m[`${runner}Merge`](config);
        for (const p of partials.reverse()) merge.add(p);
        const r = merge.result();
        const got = runner === 'NeesMonteCarlo' ? json({ meanNees: r.meanNees, singleRunNees: r.singleRunNees, snapshot: r.snapshot }) : json(r);
        out.push({ of, done: merge.isDone, wanted: merge.wanted().length, same: got === one, cells: partials.reduce((n, p) => n + p.cells.length, 0) });
        merge.free();
      }
      return { one: JSON.parse(one), out };
    },
    [mod, runner, config, ks],
  );

const RUNS = 'runs/ekf_slam_runs.js';

describe('a long run in K shards, merged by the package in the browser, is the one-worker run', () => {
  for (const [name, mod, runner, config, check] of [
    ['the seed pool', RUNS, 'SeedPool', { seeds: 3, laps: 1 }, (one) => assert.equal(one.perSeed.length, 3)],
    [
      'the loop-length sweep, each batch stopped once it stays out',
      RUNS,
      'LoopLengthSweep',
      { fromM: 10, toM: 34, stepM: 8, runs: 5, laps: 2, batches: 3, stop: 'perBatch' },
      (one) => assert.ok(one.points.at(-1).seeds.length < 3, 'a batch that stayed out is skipped at the last length'),
    ],
    ['the gate sweep', RUNS, 'GateSweep', { gates: [3, 20], seeds: 2, laps: 1 }, (one) => assert.equal(one.points.length, 2)],
    [
      'the clutter sweep, stopped where the list stops helping',
      RUNS,
      'ClutterSweep',
      { rates: [0.5, 6, 12, 16], seeds: 2, steps: 150 },
      (one) => assert.ok(one.points.length < 4 && one.listStopsHelpingAt !== undefined, 'the sweep stops before its last rate'),
    ],
    ['the NEES Monte Carlo', RUNS, 'NeesMonteCarlo', { runs: 5, laps: 1, seed: 3 }, (one) => assert.equal(one.meanNees.length, one.snapshot.stepsPerRun)],
  ]) {
    test(`${name}: K = 1, 2, 3`, async () => {
      const { one, out } = await split(mod, runner, config, [1, 2, 3]);
      check(one);
      for (const r of out) {
        assert.ok(r.done, `${runner} in ${r.of} shards: the merge is done`);
        assert.equal(r.wanted, 0);
        assert.ok(r.same, `${runner} in ${r.of} shards: the merged result differs from the one-worker run`);
      }
      assert.deepEqual(w.problems, []);
    });
  }

  test('a merge refuses another config’s partial, and a share of no cell, with errors that say so', async () => {
    const r = await w.page.evaluate(async () => {
      const m = await import('./pkg/runs/ekf_slam_runs.js');
      await m.default();
      const s = new m.SeedPoolShare({ seeds: 2, laps: 1 }, { cells: [1] });
      while (!s.isDone) s.advance(10000);
      const p = s.result();
      s.free();
      const merge = new m.SeedPoolMerge({ seeds: 3, laps: 1 });
      const caught = (f) => {
        try {
          f();
          return null;
        } catch (e) {
          return e.message;
        }
      };
      const other = caught(() => merge.add(p));
      const none = caught(() => new m.SeedPoolShare({ seeds: 2, laps: 1 }, { cells: [9] }));
      const shape = caught(() => new m.SeedPoolShare({ seeds: 2, laps: 1 }, { every: 2 }));
      const waits = merge.waitingFor;
      merge.free();
      return { other, none, shape, waits };
    });
    assert.match(r.other, /partial.*another seedPool config/);
    assert.match(r.none, /share.*cell 9 is not one of the 4 cells/);
    assert.match(r.shape, /share must be \{ shard: \{ k, of \} \} or \{ cells: \[index, …\] \}/);
    assert.equal(r.waits, 0, 'the refused partial left the merge waiting for its first cell');
  });
});
