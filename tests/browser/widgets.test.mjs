// The chapter's page in headless Chromium: each widget renders cleanly, and each does
// the one thing the chapter relies on it for, read from its data-* readouts.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import { slam } from '../node/load.mjs';
import { defs } from '../../scripts/attribute-defs.mjs';
import { rgbOf } from './theme-checks.mjs';
import { chapterSession, clickButton, num, outDir, pngStats, settled, shadowText, startGapProbe, stopGapProbe, waitRun, waitState, watchedPage } from './harness.mjs';

const WIDGETS = ['ekf-loop-lab', 'ekf-nees-chart', 'ekf-scaling-meter', 'ekf-poisoned-web', 'ekf-real-data'];

let w; // { page, context, problems } at desktop size, reduced motion (nothing autoplays)
const chapter = chapterSession(async () => {
  w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
  await w.page.goto(chapter.url);
});

async function shot(page, selector, name) {
  const buf = await page.locator(selector).screenshot();
  writeFileSync(`${outDir}/${name}.png`, buf);
  return buf;
}

describe('the chapter page', () => {
  test('every widget renders, with no console error and no failed request', async () => {
    for (const tag of WIDGETS) {
      const state = await waitState(w.page, tag, ['ready', 'deferred']);
      // The real-data widget is far below the fold: it waits to be scrolled near.
      assert.equal(state, tag === 'ekf-real-data' ? 'deferred' : 'ready', tag);
    }
    assert.deepEqual(w.problems, []);
  });

  test('under prefers-reduced-motion nothing autoplays', async () => {
    const s0 = await num(w.page, 'ekf-loop-lab', 'data-step');
    await w.page.waitForTimeout(600);
    assert.equal(await num(w.page, 'ekf-loop-lab', 'data-step'), s0);
    assert.notEqual(await w.page.getAttribute('ekf-loop-lab', 'data-playing'), 'true');
  });

  test('loop lab: the diagonal-only ablation shrinks the claimed map σ at least tenfold', async () => {
    const lab = 'ekf-loop-lab';
    // Two laps (the widget's default run length; +100 stops at its end): the chapter
    // reads its numbers after the loop has closed.
    const end = 2 * (await num(w.page, lab, 'data-steps-per-lap'));
    while ((await num(w.page, lab, 'data-step')) < end) {
      await clickButton(w.page, lab, '+100 steps');
      await settled(w.page, lab);
    }
    const step = await num(w.page, lab, 'data-step');
    assert.equal(step, end, `step ${step}`);
    const honest = await num(w.page, lab, 'data-claimed-sigma');
    const honestRmse = await num(w.page, lab, 'data-map-rmse');
    await shot(w.page, lab, 'loop-lab');
    await w.page.locator(lab).getByLabel('Diagonal only', { exact: false }).check();
    await w.page.waitForFunction((s) => document.querySelector(s).getAttribute('data-diagonal-only') === 'true', lab);
    await settled(w.page, lab);
    assert.equal(await num(w.page, lab, 'data-step'), step, 'the ablated run is replayed to the same step');
    const ablated = await num(w.page, lab, 'data-claimed-sigma');
    const ablatedRmse = await num(w.page, lab, 'data-map-rmse');
    console.log(`claimed σ ${honest} → ${ablated} (×${(honest / ablated).toFixed(1)}); RMSE ${honestRmse} → ${ablatedRmse}`);
    assert.ok(honest > 0 && ablated > 0, `claimed σ ${honest}, ${ablated}`);
    assert.ok(honest / ablated >= 10, `claimed σ only fell from ${honest} to ${ablated}`);
    await shot(w.page, lab, 'loop-lab-ablated');
    await w.page.locator(lab).getByLabel('Diagonal only', { exact: false }).uncheck();
    await w.page.waitForFunction((s) => document.querySelector(s).getAttribute('data-diagonal-only') === 'false', lab);
    await settled(w.page, lab);
  });

  test('loop lab: speed is a multiple of real time, and 1× plays one lab step per dt of wall time', async () => {
    const lab = 'ekf-loop-lab';
    // The slider's stops, from 1× (the lab's dt = 0.1 s per step) up.
    const stops = await w.page.locator(lab).evaluate((host) => {
      const input = host.shadowRoot.querySelector('input[type=range]');
      const out = [];
      for (let i = Number(input.min); i <= Number(input.max); i++) {
        input.value = String(i);
        input.dispatchEvent(new Event('input'));
        out.push(input.getAttribute('aria-valuetext'));
      }
      return out;
    });
    assert.equal(stops[0], '1×');
    await w.page.evaluate((s) => document.querySelector(s).setAttribute('speed', '1'), lab);
    assert.equal(await num(w.page, lab, 'data-speed'), 1);
    // The test before left the lab at the end of its run.
    await clickButton(w.page, lab, 'Reset');
    await settled(w.page, lab);
    // The lab's time step, World.dt, as the widget reads it from the package.
    const dt = await num(w.page, lab, 'data-dt');
    assert.ok(dt > 0, `dt ${dt}`);
    const s0 = await num(w.page, lab, 'data-step');
    const t0 = Date.now();
    await clickButton(w.page, lab, 'Play');
    await w.page.waitForTimeout(2000);
    await clickButton(w.page, lab, 'Pause');
    const wall = (Date.now() - t0) / 1000;
    const steps = (await num(w.page, lab, 'data-step')) - s0;
    console.log(`speed stops ${stops.join(' ')}; at 1× ${steps} steps in ${wall.toFixed(2)} s of wall time (dt ${dt} s)`);
    // Real time: wall / dt steps, less what the clicks' round trips and the first frame cost.
    assert.ok(steps <= wall / dt + 1 && steps >= (0.7 * wall) / dt, `${steps} steps in ${wall} s at dt ${dt}`);
    await w.page.evaluate((s) => document.querySelector(s).removeAttribute('speed'), lab);
  });

  test('NEES chart: a Monte Carlo completes in a worker and draws its band and mean line', async () => {
    const el = 'ekf-nees-chart';
    // Main-thread responsiveness while the worker runs: the longest gap between frames.
    await startGapProbe(w.page);
    await clickButton(w.page, el, 'Run Monte Carlo');
    await waitRun(w.page, el, 'monte-carlo', ['running'], 5000).catch(() => {});
    await waitRun(w.page, el, 'monte-carlo', ['done'], 180000);
    const maxGap = await stopGapProbe(w.page);
    const steps = await num(w.page, el, 'data-steps');
    const [lo, hi] = (await w.page.getAttribute(el, 'data-band')).split(',').map(Number);
    console.log(`NEES: ${steps} steps, band [${lo}, ${hi}], mean ${await num(w.page, el, 'data-mean-nees')}, longest frame gap ${maxGap.toFixed(0)} ms`);
    assert.ok(steps > 100, `steps ${steps}`);
    assert.ok(lo > 0 && lo < 3 && hi > 3, `band [${lo}, ${hi}] should bracket 3, the dimension of the pose`);
    assert.ok(maxGap < 1000, `the page froze for ${maxGap} ms`);
    const png = await shot(w.page, el, 'nees-chart');
    // Band fill: rgba(123,63,179,0.16) over white; mean line: #7b3fb3.
    const s = pngStats(png, { band: [234, 224, 243], mean: [123, 63, 179] }, 10);
    assert.ok(s.counts.band > 2000, `band pixels: ${s.counts.band}`);
    assert.ok(s.counts.mean > 300, `mean-line pixels: ${s.counts.mean}`);

    // Single-run mode: run 1's trace with the single-run band drawn beside the M-run band.
    await w.page.locator(el).getByLabel('Show').selectOption('single');
    await w.page.waitForFunction((sel) => document.querySelector(sel).getAttribute('data-mode') === 'single', el);
    const one = pngStats(await shot(w.page, el, 'nees-chart-single'), {
      singleBand: [252, 239, 230],
      line: [230, 97, 1],
    }, 6);
    assert.ok(one.counts.singleBand > 2000, `single-run band pixels: ${one.counts.singleBand}`);
    assert.ok(one.counts.line > 300, `single-run line pixels: ${one.counts.line}`);
    await w.page.locator(el).getByLabel('Show').selectOption('mean');
  });

  test('NEES chart: comparing linearizations on a 20 m loop draws three curves; the invariant filter stays inside more', async () => {
    const el = 'ekf-nees-chart';
    // 20 m: the shortest loop at which the standard filter's mean leaves the band (F7).
    // The slider is set without a change event, so only the tick below starts a run.
    await w.page.locator(el).evaluate((host) => {
      const input = host.shadowRoot.querySelector('input[type=range]');
      input.value = '20';
      input.dispatchEvent(new Event('input'));
    });
    await startGapProbe(w.page);
    await w.page.locator(el).getByLabel('Compare linearizations').check();
    assert.equal(await w.page.getAttribute(el, 'data-state'), 'running');
    await waitRun(w.page, el, 'monte-carlo', ['done'], 120000);
    const maxGap = await stopGapProbe(w.page);
    const attr = (a) => w.page.getAttribute(el, a);
    const variants = await attr('data-variants');
    const inside = {
      standard: await num(w.page, el, 'data-inside-standard'),
      firstEstimates: await num(w.page, el, 'data-inside-first-estimates'),
      rightInvariant: await num(w.page, el, 'data-inside-right-invariant'),
    };
    const lastThird = {
      standard: await num(w.page, el, 'data-last-third-standard'),
      firstEstimates: await num(w.page, el, 'data-last-third-first-estimates'),
      rightInvariant: await num(w.page, el, 'data-last-third-right-invariant'),
    };
    console.log(
      `NEES compare at ${await attr('data-loop-length')} m, ${await attr('data-steps')} steps, band ${await attr('data-band')}, ` +
        `${await attr('data-monte-carlo-seconds')} s, longest frame gap ${maxGap.toFixed(0)} ms; inside ${JSON.stringify(inside)}; last third ${JSON.stringify(lastThird)}`,
    );
    assert.equal(await num(w.page, el, 'data-loop-length'), 20);
    assert.equal(variants, 'standard,firstEstimates,rightInvariant');
    assert.equal(await num(w.page, el, 'data-curves'), 3);
    for (const [k, f] of Object.entries(inside)) assert.ok(f >= 0 && f <= 1, `${k}: inside fraction ${f}`);
    assert.ok(inside.rightInvariant > inside.standard, `right-invariant ${inside.rightInvariant} vs standard ${inside.standard}`);
    assert.ok(maxGap < 1000, `the page froze for ${maxGap} ms`);
    await shot(w.page, el, 'nees-chart-compare');
    // Each curve is really on the chart (the plot alone, not the legend's swatches):
    // pixels of its own colour (--ekf-est, --ekf-cand and --ekf-anti, the light set's). The
    // two exits' curves run close together and the invariant one is drawn
    // over the first-estimates one, so the latter shows less.
    const png = await w.page.locator(el).locator('.chart').screenshot();
    const ink = (name) => rgbOf(defs.COLOURS.find((c) => c.name === name).light);
    const s = pngStats(png, { standard: ink('est'), firstEstimates: ink('cand'), rightInvariant: ink('anti') }, 10);
    console.log(`curve pixels: ${JSON.stringify(s.counts)}`);
    for (const [k, c] of Object.entries(s.counts)) assert.ok(c > 100, `${k} curve pixels: ${c}`);
  });

  test('scaling meter: ≥ 6 timed points; its exponent, fit and note are the package fit of its own series', async () => {
    const el = 'ekf-scaling-meter';
    // A lower stopping time than the page's 100 ms keeps this stage short; it is the
    // widget's own max-ms parameter.
    await w.page.evaluate((s) => document.querySelector(s).setAttribute('max-ms', '8'), el);
    await clickButton(w.page, el, 'Measure');
    await waitRun(w.page, el, 'measurement', ['done'], 240000);
    const points = await num(w.page, el, 'data-points');
    const p = await num(w.page, el, 'data-exponent');
    const [c0, c1, c2] = (await w.page.getAttribute(el, 'data-fit')).split(',').map(Number);
    console.log(
      `scaling: ${points} points, exponent ${p}, fit ms ≈ ${c0} + ${c1} N + ${c2} N²; [N, ms, updates]: ${await w.page.getAttribute(el, 'data-series')}`,
    );
    assert.ok(points >= 6, `points ${points}`);
    // The times are this machine's, under whatever else it runs, so the test does not bound
    // the exponent; it checks that the widget shows the Rust fit of the times it shows.
    const series = JSON.parse(await w.page.getAttribute(el, 'data-series'));
    const fit = slam.ScalingMeter.fitPoints(
      series.map(([n, ms, updates]) => ({
        landmarks: n,
        dim: 3 + 2 * n,
        entriesPerUpdate: (3 + 2 * n) ** 2,
        entriesPerPrediction: 0,
        msPerUpdate: ms,
        updates,
        covarianceBytes: 0,
      })),
    );
    assert.equal(p, fit.exponent);
    assert.deepEqual([c0, c1, c2], [fit.c0, fit.c1, fit.c2]);
    assert.equal(await num(w.page, el, 'data-fit-points'), fit.points);
    assert.equal(await num(w.page, el, 'data-fit-from'), fit.fromLandmarks);
    assert.equal(await w.page.getAttribute(el, 'data-fit-knee'), String(fit.knee ?? 'none'));
    // The note under the table says which of the points the projection rests on, as the
    // Rust fit reports them.
    const fitPoints = await num(w.page, el, 'data-fit-points');
    const fitFrom = await num(w.page, el, 'data-fit-from');
    assert.ok(fitPoints >= 2 && fitPoints <= points, `fit rests on ${fitPoints} of ${points}`);
    const note = await w.page.evaluate(
      (s) => [...document.querySelector(s).shadowRoot.querySelectorAll('p.note')].map((e) => e.textContent).find((t) => t.startsWith('Projection')),
      el,
    );
    assert.ok(note && note.includes(`${fitPoints} point`) && note.includes(`N ≥ ${fitFrom}`), `note: ${note}`);
    // The table's projections are the Rust fit's quadratic: at N = 10⁴ the row shows
    // c0 + c1 N + c2 N², and the N² term dominates there.
    assert.ok(c2 > 0, `c2 ${c2}`);
    const projected = await w.page.locator(el).locator('.scroll table tbody tr').nth(2).locator('td').nth(4).textContent();
    console.log(`projected time per observation at N = 10⁴: ${projected} (fit: ${(c0 + c1 * 1e4 + c2 * 1e8).toPrecision(4)} ms)`);
    assert.ok(projected && projected !== '—', `projection at 10⁴: ${projected}`);
    await shot(w.page, el, 'scaling-meter');
  });

  test('poisoned web: raising the clutter rate raises the candidate count', async () => {
    const el = 'ekf-poisoned-web';
    const setClutter = async (v) => {
      const input = w.page.locator(el).getByRole('slider', { name: 'Clutter' });
      await input.fill(String(v));
      await w.page.waitForFunction(([s, v]) => Number(document.querySelector(s).getAttribute('data-clutter')) === v, [el, v]);
      await settled(w.page, el);
    };
    await setClutter(0);
    for (let i = 0; i < 3; i++) await clickButton(w.page, el, '+100 steps');
    await settled(w.page, el);
    const step = await num(w.page, el, 'data-step');
    const clean = await num(w.page, el, 'data-candidate-events');
    await setClutter(2);
    assert.equal(await num(w.page, el, 'data-step'), step);
    const dirty = await num(w.page, el, 'data-candidate-events');
    console.log(`candidate sightings after ${step} steps: clutter 0 → ${clean}, clutter 2 → ${dirty}`);
    assert.ok(dirty > clean, `clutter 0: ${clean}, clutter 2: ${dirty}`);
    await shot(w.page, el, 'poisoned-web');
  });

  test('real data: the replay of the UTIAS run beats dead reckoning tenfold; "run to the end" never stalls a frame 50 ms', async () => {
    const el = 'ekf-real-data';
    await w.page.locator(el).scrollIntoViewIfNeeded();
    await waitState(w.page, el, ['ready']);
    await clickButton(w.page, el, '+60 s');
    await settled(w.page, el);
    assert.ok((await num(w.page, el, 'data-t')) >= 60);
    await startGapProbe(w.page);
    await clickButton(w.page, el, 'Run to the end');
    await w.page.waitForFunction((s) => document.querySelector(s).getAttribute('data-done') === 'true', el, { timeout: 60000 });
    const maxGap = await stopGapProbe(w.page);
    const pose = await num(w.page, el, 'data-pose-rmse');
    const dr = await num(w.page, el, 'data-dead-reckoning-rmse');
    console.log(
      `UTIAS known: pose RMSE ${pose} m, dead reckoning ${dr} m, landmarks ${await num(w.page, el, 'data-landmarks')}; ` +
        `run to the end: longest frame gap ${maxGap.toFixed(1)} ms`,
    );
    assert.ok(pose > 0 && pose * 10 <= dr, `pose RMSE ${pose} against dead reckoning ${dr}`);
    assert.ok(maxGap <= 50, `a frame waited ${maxGap} ms during "run to the end"`);
    // The end of the run is announced once, in words.
    assert.match(await shadowText(w.page, el, '[aria-live]'), /^Replay complete: .*pose RMSE/);
    await shot(w.page, el, 'real-data');
  });

  test('poisoned web: replaying its whole run (three laps) after a setting changed never stalls a frame 50 ms', async () => {
    const el = 'ekf-poisoned-web';
    await w.page.evaluate((s) => document.querySelector(s).setAttribute('clutter-rate', '3'), el);
    await settled(w.page, el);
    const end = await num(w.page, el, 'data-max-steps');
    while ((await num(w.page, el, 'data-step')) < end) {
      await clickButton(w.page, el, '+100 steps');
      await settled(w.page, el);
    }
    const step = await num(w.page, el, 'data-step');
    await startGapProbe(w.page);
    const t0 = Date.now();
    await w.page.evaluate((s) => document.querySelector(s).setAttribute('gate', '20'), el);
    await w.page.waitForFunction((s) => document.querySelector(s).getAttribute('data-gate') === '20', el, { timeout: 30000 });
    await settled(w.page, el);
    const ms = Date.now() - t0;
    const maxGap = await stopGapProbe(w.page);
    console.log(`poisoned web: replay to step ${step} at clutter 3 took ${ms} ms, longest frame gap ${maxGap.toFixed(1)} ms`);
    assert.equal(await num(w.page, el, 'data-step'), step);
    assert.ok(maxGap <= 50, `a frame waited ${maxGap} ms during the replay`);
    for (const a of ['clutter-rate', 'gate']) await w.page.evaluate(([s, a]) => document.querySelector(s).removeAttribute(a), [el, a]);
    await settled(w.page, el);
  });

  test('live regions announce the end of a lap, not every frame', async () => {
    const lab = 'ekf-loop-lab';
    // The readouts change every frame and are not live; one polite region per widget is.
    for (const tag of WIDGETS) {
      const live = await w.page.locator(tag).evaluate((host) =>
        [...host.shadowRoot.querySelectorAll('[aria-live]')].map((e) => `${e.getAttribute('aria-live')}:${e.className}`),
      );
      assert.deepEqual(live, ['polite:sr-only'], tag);
    }
    await clickButton(w.page, lab, 'Reset');
    await settled(w.page, lab);
    await w.page.locator(lab).evaluate((host) => {
      window.__announced = [];
      const live = host.shadowRoot.querySelector('[aria-live]');
      new MutationObserver(() => window.__announced.push(live.textContent)).observe(live, { childList: true, characterData: true, subtree: true });
    });
    await w.page.evaluate((s) => document.querySelector(s).setAttribute('speed', '50'), lab);
    // Play stops by itself at the end of lap 1 (the lab's default stop).
    await clickButton(w.page, lab, 'Play');
    await w.page.waitForFunction((s) => document.querySelector(s).getAttribute('data-playing') === 'false', lab, { timeout: 20000 });
    const announced = await w.page.evaluate(() => window.__announced);
    const step = await num(w.page, lab, 'data-step');
    console.log(`after ${step} steps at 50×: announced ${JSON.stringify(announced)}`);
    assert.equal(announced.length, 1, `${announced.length} announcements in ${step} steps`);
    assert.match(announced[0], /^Lap 1 done at step \d+: claimed map σ .+, actual map error .+/);
    await w.page.evaluate((s) => document.querySelector(s).removeAttribute('speed'), lab);
  });

  test('screenshots are not blank', async () => {
    for (const name of ['loop-lab', 'nees-chart', 'nees-chart-compare', 'scaling-meter', 'poisoned-web', 'real-data']) {
      const { readFileSync } = await import('node:fs');
      const s = pngStats(readFileSync(`${outDir}/${name}.png`));
      assert.ok(s.distinct >= 64, `${name}.png has only ${s.distinct} colours`);
    }
    assert.deepEqual(w.problems, []);
  });
});

/** Installed before the page's scripts: keeps, per observed element, the Intersection-
 * and ResizeObservers watching it, and counts animation-frame callbacks run. */
function instrumentObservers() {
  const watch = (Ctor) => {
    const live = new Map(); // observer → its observed elements
    const { observe, unobserve, disconnect } = Ctor.prototype;
    Ctor.prototype.observe = function (target, ...rest) {
      if (!live.has(this)) live.set(this, new Set());
      live.get(this).add(target);
      return observe.call(this, target, ...rest);
    };
    Ctor.prototype.unobserve = function (target) {
      live.get(this)?.delete(target);
      return unobserve.call(this, target);
    };
    Ctor.prototype.disconnect = function () {
      live.delete(this);
      return disconnect.call(this);
    };
    return (el) => [...live.values()].filter((targets) => targets.has(el)).length;
  };
  const io = watch(IntersectionObserver);
  const ro = watch(ResizeObserver);
  window.__observers = (el) => ({ intersection: io(el), resize: ro(el) });
  let frames = 0;
  const raf = window.requestAnimationFrame.bind(window);
  window.requestAnimationFrame = (cb) => raf((t) => (frames++, cb(t)));
  window.__frames = () => frames;
}

describe('on and off the page', () => {
  test('a playing widget removed from the page stops and lets go of its observers; re-inserted, it plays again', async () => {
    const p = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await p.context.addInitScript(instrumentObservers);
    await p.page.goto(chapter.url);
    // The three widgets with a play button, and the readout that shows them moving.
    for (const [tag, readout] of [
      ['ekf-loop-lab', 'data-step'],
      ['ekf-poisoned-web', 'data-step'],
      ['ekf-real-data', 'data-t'],
    ]) {
      // The real-data widget loads its run once it is near the viewport.
      await p.page.locator(tag).scrollIntoViewIfNeeded();
      await waitState(p.page, tag, ['ready']);
      const observers = () => p.page.evaluate((t) => window.__observers(document.querySelector(t)), tag);
      assert.deepEqual(await observers(), { intersection: 1, resize: 1 }, `${tag} on the page`);
      const playsOn = async (what) => {
        const before = await num(p.page, tag, readout);
        await clickButton(p.page, tag, 'Play');
        await p.page.waitForFunction(
          ([t, a, v]) => Number(document.querySelector(t).getAttribute(a)) > v,
          [tag, readout, before],
          { timeout: 10000, polling: 50 },
        ).catch(() => assert.fail(`${tag} ${what}: Play did not advance ${readout} from ${before}`));
      };
      await playsOn('before removal');

      // Removed while playing: parked on window, so only a leak could keep it working.
      const removed = await p.page.evaluate(([t, a]) => {
        const el = document.querySelector(t);
        window.__parked = { el, parent: el.parentNode, next: el.nextSibling };
        el.remove();
        return { frames: window.__frames(), readout: el.getAttribute(a) };
      }, [tag, readout]);
      await p.page.waitForTimeout(600);
      const off = await p.page.evaluate(
        (a) => ({
          frames: window.__frames(),
          readout: window.__parked.el.getAttribute(a),
          playing: window.__parked.el.getAttribute('data-playing'),
          observers: window.__observers(window.__parked.el),
        }),
        readout,
      );
      assert.equal(off.frames - removed.frames, 0, `${tag}: ${off.frames - removed.frames} animation frames ran after removal`);
      assert.equal(off.readout, removed.readout, `${tag} moved on after removal`);
      assert.equal(off.playing, 'false', `${tag} still claims to play off the page`);
      assert.deepEqual(off.observers, { intersection: 0, resize: 0 }, `${tag}: observers outlive the removal`);

      // Re-inserted where it was: watched again, paused, and Play works.
      await p.page.evaluate(() => {
        const { el, parent, next } = window.__parked;
        parent.insertBefore(el, next);
        delete window.__parked;
      });
      assert.deepEqual(await observers(), { intersection: 1, resize: 1 }, `${tag} re-inserted`);
      assert.equal(await p.page.getAttribute(tag, 'data-playing'), 'false');
      await playsOn('after re-insertion');
      await clickButton(p.page, tag, 'Pause');
    }
    assert.deepEqual(p.problems, []);
    await p.context.close();
  });
});

describe('keyboard', () => {
  test('every control is reachable with Tab', async () => {
    const k = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await k.page.goto(chapter.url);
    for (const tag of WIDGETS) await waitState(k.page, tag, ['ready', 'deferred']);
    const reached = new Set();
    for (let i = 0; i < 80; i++) {
      await k.page.keyboard.press('Tab');
      const id = await k.page.evaluate(() => {
        const host = document.activeElement;
        const inner = host?.shadowRoot?.activeElement;
        if (!inner) return null;
        const label = inner.closest('label')?.textContent?.trim() || inner.getAttribute('aria-label') || inner.textContent?.trim();
        return `${host.localName}: ${label}`;
      });
      if (id) reached.add(id);
    }
    const want = [
      ['ekf-loop-lab', 'Play'],
      ['ekf-loop-lab', 'Step'],
      ['ekf-loop-lab', 'Speed'],
      ['ekf-loop-lab', 'Seed'],
      ['ekf-loop-lab', 'Reset'],
      ['ekf-loop-lab', 'Diagonal only'],
      ['ekf-nees-chart', 'Loop length'],
      ['ekf-nees-chart', 'Run Monte Carlo'],
      ['ekf-nees-chart', 'Show'],
      ['ekf-nees-chart', 'Compare linearizations'],
      ['ekf-scaling-meter', 'Measure'],
      ['ekf-poisoned-web', 'Clutter'],
      ['ekf-poisoned-web', 'Gate'],
      ['ekf-poisoned-web', 'Provisional list'],
    ];
    const list = [...reached];
    for (const [tag, label] of want)
      assert.ok(list.some((r) => r.startsWith(`${tag}: ${label}`)), `${tag} "${label}" never got focus; reached: ${list.join(' | ')}`);
    assert.deepEqual(k.problems, []);
    await k.context.close();
  });
});

describe('layout', () => {
  test('at 360 px wide nothing overflows sideways, and the loop lab autoplays when motion is allowed', async () => {
    const m = await watchedPage(chapter.browser, { viewport: { width: 360, height: 780 }, deviceScaleFactor: 2 });
    await m.page.goto(chapter.url);
    // Loaded (the loop lab autoplays: it is running).
    for (const tag of WIDGETS) await waitState(m.page, tag, ['ready', 'running', 'deferred']);
    const overflow = await m.page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    assert.ok(overflow <= 0, `page is ${overflow}px wider than the viewport`);
    for (const tag of WIDGETS) {
      const box = await m.page.locator(tag).boundingBox();
      assert.ok(box.x >= 0 && box.x + box.width <= 360, `${tag} spans ${box.x}…${box.x + box.width}`);
    }
    const s0 = await num(m.page, 'ekf-loop-lab', 'data-step');
    await m.page.waitForTimeout(800);
    assert.ok((await num(m.page, 'ekf-loop-lab', 'data-step')) > s0, 'autoplay did not advance the loop lab');
    // The comparison's chart, legend and per-filter table must fit the phone too.
    await m.page.locator('ekf-nees-chart').getByLabel('Compare linearizations').check();
    await waitRun(m.page, 'ekf-nees-chart', 'monte-carlo', ['done'], 120000);
    assert.equal(await num(m.page, 'ekf-nees-chart', 'data-curves'), 3);
    const after = await m.page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    assert.ok(after <= 0, `with the comparison drawn the page is ${after}px wider than the viewport`);
    await shot(m.page, 'ekf-nees-chart', 'nees-chart-360');
    writeFileSync(`${outDir}/page-360.png`, await m.page.screenshot({ fullPage: true }));
    assert.deepEqual(m.problems, []);
    await m.context.close();
  });

  test('desktop full-page screenshot', async () => {
    writeFileSync(`${outDir}/page-desktop.png`, await w.page.screenshot({ fullPage: true }));
    const { readFileSync } = await import('node:fs');
    assert.ok(pngStats(readFileSync(`${outDir}/page-desktop.png`)).distinct >= 64);
  });
});
