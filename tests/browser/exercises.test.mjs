// Exercises 4 and 5 of the chapter through the page, read from the widgets' data-*
// readouts: the loop lab stops at a lap's end and shows the ablation's lie at its default
// seed, and pools seeds in a worker; the NEES chart states its one "stays out" rule and
// its readouts keep to it, computes the runs for a band of half the width, keeps its
// y-range across loop lengths, answers a hover, and sweeps loop lengths. Where the page
// reports what the package computes, the test computes it again with the package in Node
// (tests/node/load.mjs) and asks for the same numbers.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import { slam, runs } from '../node/load.mjs';
import { breakableWorkers, clickButton, launch, num, outDir, pngStats, settled, shadowText, startServer, waitRun, waitState, watchedPage } from './harness.mjs';

let server;
let browser;
let w; // desktop, reduced motion: nothing starts by itself

before(async () => {
  server = await startServer();
  browser = await launch();
  w = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
  await w.page.goto(server.url);
  for (const tag of ['ekf-loop-lab', 'ekf-nees-chart']) await waitState(w.page, tag, ['ready']);
});

after(async () => {
  await browser?.close();
  await server?.close();
});

const LAB = 'ekf-loop-lab';
const NEES = 'ekf-nees-chart';
const attr = (page, tag, name) => page.getAttribute(tag, name);
const setAttr = (page, tag, name, value) =>
  page.evaluate(([t, n, v]) => (v === null ? document.querySelector(t).removeAttribute(n) : document.querySelector(t).setAttribute(n, v)), [tag, name, value]);
const until = (page, tag, name, want, timeout = 60000) =>
  page
    .waitForFunction(([t, n, v]) => document.querySelector(t).getAttribute(n) === v, [tag, name, String(want)], { timeout, polling: 50 })
    .catch(async () => assert.fail(`${tag} ${name} stayed ${await attr(page, tag, name)}, not ${want}`));

/** Plays the lab until play stops by itself; returns the step it stopped at. */
async function playUntilPaused(page) {
  await clickButton(page, LAB, 'Play');
  await until(page, LAB, 'data-playing', 'false');
  await settled(page, LAB);
  return num(page, LAB, 'data-step');
}

/** Every element of a widget's shadow root lies inside the widget's box (its paint is
 * contained, so what sticks out is cut off); returns the ones that do not. */
const clipped = (page, tag) =>
  page.locator(tag).evaluate((host) => {
    const box = host.getBoundingClientRect();
    const out = [];
    for (const e of host.shadowRoot.querySelectorAll('*')) {
      if (e.closest('.uplot') && !e.matches('.uplot')) continue;
      const r = e.getBoundingClientRect();
      if (r.width === 0 || r.height === 0 || getComputedStyle(e).visibility === 'hidden') continue;
      if (r.left < box.left - 0.5 || r.right > box.right + 0.5) out.push(`${e.localName}.${e.className}: ${(e.textContent ?? '').slice(0, 60)} (${r.left.toFixed(0)}…${r.right.toFixed(0)} of ${box.left.toFixed(0)}…${box.right.toFixed(0)})`);
    }
    return out;
  });

describe('exercise 4 in the loop lab', () => {
  test('the default seed is the package’s, and the page types none', async () => {
    const want = slam.defaultLoopSeed();
    assert.equal(await attr(w.page, LAB, 'seed'), null, 'index.html gives the loop lab no seed');
    assert.equal(await num(w.page, LAB, 'data-seed'), want);
    assert.equal(await num(w.page, LAB, 'data-default-seed'), want);
    assert.equal(await w.page.locator(LAB).getByLabel('Seed', { exact: true }).inputValue(), String(want));
  });

  test('play stops exactly at the end of lap 1, where the default seed shows the lesson: the honest filter the wrong side of honest, the ablated one a lie well over tenfold (the chapter’s floors)', async () => {
    await setAttr(w.page, LAB, 'speed', '50');
    await clickButton(w.page, LAB, 'Reset');
    await settled(w.page, LAB);
    assert.ok(await w.page.locator(LAB).getByLabel('Stop at the end of lap 1').isChecked(), 'stopping at lap 1 is on by default');
    const lap = await num(w.page, LAB, 'data-steps-per-lap');
    // The lap's length in steps is the package's: World.stepsPerLap.
    assert.equal(lap, new slam.LoopLab().world().stepsPerLap);
    await w.page.locator(LAB).evaluate((host) => {
      window.__said = [];
      const live = host.shadowRoot.querySelector('[aria-live]');
      new MutationObserver(() => window.__said.push(live.textContent)).observe(live, { childList: true, characterData: true, subtree: true });
    });
    assert.equal(await playUntilPaused(w.page), lap, 'play pauses at the lap’s last step');
    assert.equal(await num(w.page, LAB, 'data-lap-end'), 1);
    assert.match(await shadowText(w.page, LAB, '.readouts'), new RegExp(`step ${lap} \\(end of lap 1\\)`));
    assert.match((await w.page.evaluate(() => window.__said)).join('|'), new RegExp(`^Lap 1 done at step ${lap}:`));
    const honest = { claimed: await num(w.page, LAB, 'data-claimed-sigma'), rmse: await num(w.page, LAB, 'data-map-rmse'), ratio: await num(w.page, LAB, 'data-ratio') };
    const liveText = () => w.page.locator(LAB).evaluate((host) => host.shadowRoot.querySelector('[aria-live]').textContent);
    const claimedShown = async () => (await shadowText(w.page, LAB, '.readouts')).match(/claimed map σ\s+(\S+ \S+)/)[1];
    const heardBefore = await liveText();
    assert.ok(heardBefore.includes(`claimed map σ ${await claimedShown()}`), heardBefore);
    await w.page.locator(LAB).getByLabel('Diagonal only', { exact: false }).check();
    await until(w.page, LAB, 'data-diagonal-only', 'true');
    await settled(w.page, LAB);
    assert.equal(await num(w.page, LAB, 'data-step'), lap, 'the ablated run is replayed to the same step');
    // The live region says the replayed state, not the honest run's lap summary.
    const heard = await liveText();
    assert.notEqual(heard, heardBefore);
    // At the end of lap 1 the chapter's number follows ours.
    assert.ok(heard.startsWith(`Replayed to step ${lap}. Diagonal only (the ablation): claimed map σ ${await claimedShown()} (the chapter: `), heard);
    const ablated = { claimed: await num(w.page, LAB, 'data-claimed-sigma'), rmse: await num(w.page, LAB, 'data-map-rmse'), ratio: await num(w.page, LAB, 'data-ratio') };
    console.log(`default seed ${await num(w.page, LAB, 'data-seed')}, end of lap 1 (step ${lap}): honest ${JSON.stringify(honest)}, ablated ${JSON.stringify(ablated)}`);
    // The chapter's lesson at its floors (the package's chapterNumbers(), the figure table's
    // F1 rows): the honest filter on the wrong side of honest but of the right order of
    // magnitude, the ablated one overstating its certainty by well over an order of magnitude.
    const chapter = slam.chapterNumbers();
    const onFloor = (p, x) => p.floorLo <= x && x <= p.floorHi;
    assert.ok(onFloor(chapter.honest.ratio, honest.ratio), `honest RMSE / claimed ${honest.ratio}`);
    assert.ok(honest.ratio > 1.5, `honest RMSE / claimed ${honest.ratio}: the wrong side of honest`);
    assert.ok(onFloor(chapter.ablated.ratio, ablated.ratio), `ablated RMSE / claimed ${ablated.ratio}`);
    assert.ok(ablated.claimed < honest.claimed && ablated.rmse > honest.rmse, 'the ablation shrinks the claim while the error grows');
    // The same numbers as the package's seed pool for this seed, bit for bit.
    const seed = await num(w.page, LAB, 'data-seed');
    const pool = new runs.SeedPool({ firstSeed: seed, seeds: 1, laps: 1 });
    while (pool.advance(100000) < 1);
    const [one] = pool.result().perSeed[0].laps;
    pool.free();
    assert.deepEqual([honest.claimed, honest.rmse, ablated.claimed, ablated.rmse], [one.honest.claimedSigmaM, one.honest.mapRmseM, one.ablated.claimedSigmaM, one.ablated.mapRmseM]);
    await w.page.locator(LAB).getByLabel('Diagonal only', { exact: false }).uncheck();
    await until(w.page, LAB, 'data-diagonal-only', 'false');
    await settled(w.page, LAB);
  });

  test('play resumes to the end of lap 2 and stops there; unticked, a lap’s end is passed', async () => {
    const lap = await num(w.page, LAB, 'data-steps-per-lap');
    await setAttr(w.page, LAB, 'laps', '3');
    assert.equal(await playUntilPaused(w.page), 2 * lap, 'from the end of lap 1, play stops at the end of lap 2');
    await w.page.locator(LAB).getByLabel('Stop at the end of lap 1').uncheck();
    await w.page.locator(LAB).getByLabel('Stop at the end of lap 2').uncheck();
    await clickButton(w.page, LAB, 'Reset');
    await settled(w.page, LAB);
    assert.equal(await playUntilPaused(w.page), 3 * lap, 'with no stop ticked, play runs to the end of the run');
    for (const k of [1, 2]) await w.page.locator(LAB).getByLabel(`Stop at the end of lap ${k}`).check();
    await setAttr(w.page, LAB, 'laps', null);
  });

  test('the estimate’s trail stays inside the map: seed 1, whose estimate drifts past the lap before the loop closes', async () => {
    await setAttr(w.page, LAB, 'seed', '1');
    await until(w.page, LAB, 'data-seed', '1');
    await settled(w.page, LAB);
    const lap = await num(w.page, LAB, 'data-steps-per-lap');
    assert.equal(await playUntilPaused(w.page), lap);
    // Truth and estimate from the package: the estimate leaves the lap's box by more than
    // the map's margin, so a map fitted to the world alone would cut its trail.
    const lab = new slam.LoopLab({ seed: 1 });
    const { ymax } = lab.world().bounds;
    let top = -Infinity;
    for (let i = 0; i < lap; i++) top = Math.max(top, lab.step(1).pose[1]);
    lab.free();
    assert.ok(top > ymax + 0.8, `the estimate reaches y = ${top}, the world ${ymax}`);
    const png = await w.page.locator(LAB).locator('canvas.view').first().screenshot();
    writeFileSync(`${outDir}/loop-lab-seed1-lap1.png`, png);
    const { PNG } = await import('pngjs');
    const img = PNG.sync.read(png);
    // The trail's colour, rgba(123,63,179,0.45) over the canvas's #fbfbfd, and the
    // jump's, rgba(123,63,179,0.7).
    const near = (i, [r, g, b], tol) => Math.abs(img.data[i] - r) <= tol && Math.abs(img.data[i + 1] - g) <= tol && Math.abs(img.data[i + 2] - b) <= tol;
    let edge = 0;
    let trail = 0;
    for (let y = 0; y < img.height; y++)
      for (let x = 0; x < img.width; x++) {
        const i = 4 * (y * img.width + x);
        if (near(i, [193, 166, 220], 12) || near(i, [162, 120, 201], 12)) {
          trail++;
          if (y < 4 || y >= img.height - 4 || x < 4 || x >= img.width - 4) edge++;
        }
      }
    assert.ok(trail > 200, `trail pixels ${trail}`);
    assert.equal(edge, 0, `${edge} trail pixels on the map's edge`);
    await setAttr(w.page, LAB, 'seed', null);
    await settled(w.page, LAB);
  });

  test('pool seeds: in a worker, pooled honest and ablated ratios on the chapter’s floors, the package’s numbers; one point per seed and filter', async () => {
    const seeds = new runs.SeedPool().result().seedsTotal;
    await clickButton(w.page, LAB, `Pool ${seeds} seeds`);
    await until(w.page, LAB, 'data-pool-state', 'done');
    const honest = await num(w.page, LAB, 'data-pool-honest-ratio');
    const ablated = await num(w.page, LAB, 'data-pool-ablated-ratio');
    console.log(`pool of ${await attr(w.page, LAB, 'data-pool-seeds')} seeds, lap 1: honest ratio ${honest}, ablated ${ablated}`);
    const chapter = slam.chapterNumbers();
    assert.ok(chapter.honest.ratio.floorLo <= honest && honest <= chapter.honest.ratio.floorHi, `pooled honest ratio ${honest}`);
    assert.ok(ablated >= chapter.ablated.ratio.floorLo, `pooled ablated ratio ${ablated}`);
    // The same pool in Node, over the lab's loop length.
    const pool = new runs.SeedPool({ straightLengthM: await num(w.page, LAB, 'data-straight-length-m') });
    while (pool.advance(100000) < 1);
    const r = pool.result();
    pool.free();
    const [p1] = r.pooled;
    assert.equal(await num(w.page, LAB, 'data-pool-seeds'), seeds);
    assert.deepEqual([honest, ablated], [p1.honest.ratio, p1.ablated.ratio]);
    const perSeed = JSON.parse(await attr(w.page, LAB, 'data-pool-per-seed'));
    assert.deepEqual(
      perSeed,
      r.perSeed.map((s) => [s.seed, s.laps[0].honest.claimedSigmaM, s.laps[0].honest.mapRmseM, s.laps[0].ablated.claimedSigmaM, s.laps[0].ablated.mapRmseM]),
    );
    const png = await w.page.locator(`${LAB} .pool-plot`).screenshot();
    writeFileSync(`${outDir}/loop-lab-pool.png`, png);
    const s = pngStats(png, { honest: [123, 63, 179], ablated: [230, 97, 1] }, 12);
    assert.ok(s.counts.honest > 5 * seeds && s.counts.ablated > 5 * seeds, `points: ${JSON.stringify(s.counts)}`);
    // Lap 2: the other lap's pool.
    await w.page.locator(LAB).getByLabel('Pool at the end of lap').selectOption('2');
    await until(w.page, LAB, 'data-pool-lap', '2');
    assert.deepEqual([await num(w.page, LAB, 'data-pool-honest-ratio'), await num(w.page, LAB, 'data-pool-ablated-ratio')], [r.pooled[1].honest.ratio, r.pooled[1].ablated.ratio]);
    await w.page.locator(LAB).getByLabel('Pool at the end of lap').selectOption('1');
    assert.match(await shadowText(w.page, LAB, '.pool-readouts'), new RegExp(`^Pooled over ${seeds} seeds at the end of lap 1`));
  });
});

describe('exercise 5 in the NEES chart', () => {
  test('the readouts keep to the stated rule, and the runs for half the width are the package’s', async () => {
    await clickButton(w.page, NEES, 'Run Monte Carlo');
    await waitRun(w.page, NEES, 'monte-carlo', ['done'], 120000);
    const rule = await shadowText(w.page, NEES, '.rule');
    assert.match(rule, /^Leaves the band and stays out means here: every step of the last third \(steps \d+–\d+\) lies outside the 40-run band/);
    const steps = await num(w.page, NEES, 'data-steps');
    const third = await num(w.page, NEES, 'data-last-third-start');
    assert.equal(third, steps - Math.floor(steps / 3) + 1);
    const last = await attr(w.page, NEES, 'data-last-inside-step');
    const out = await attr(w.page, NEES, 'data-stays-out');
    console.log(`NEES at 14 m: last inside ${last}, stays out ${out}, last-third mean ${await attr(w.page, NEES, 'data-last-third-mean')}`);
    assert.equal(out === 'true', last === 'none' || Number(last) < third, `stays out ${out} with the last step inside ${last} and the last third from ${third}`);
    assert.match(rule, new RegExp(out === 'true' ? 'it stays out\\.$' : 'it does not stay out\\.$'));
    // The lab's own summary, computed again in Node from the same config.
    const lab = new slam.NeesLab({ straightLengthM: 14, runs: 40, seed: 1 });
    while (lab.advance(100000) < 1);
    const snap = lab.snapshot();
    lab.free();
    assert.equal(out, String(snap.staysOut));
    assert.equal(last, snap.lastInsideStep === undefined ? 'none' : String(snap.lastInsideStep));
    const half = await num(w.page, NEES, 'data-runs-for-half-band');
    assert.equal(half, slam.NeesLab.runsForBandFraction(40));
    const [lo, hi] = (await attr(w.page, NEES, 'data-band')).split(',').map(Number);
    const [hlo, hhi] = (await attr(w.page, NEES, 'data-half-band')).split(',').map(Number);
    assert.ok(hhi - hlo <= (hi - lo) / 2, `half band [${hlo}, ${hhi}] against [${lo}, ${hi}]`);
    assert.match(await shadowText(w.page, NEES, '.legend'), new RegExp(`the ${half}-run band \\[${hlo.toFixed(2)}, ${hhi.toFixed(2)}\\], half as wide`));
  });

  test('hovering the chart reads out the step, the mean NEES and inside or outside', async () => {
    const over = await w.page.locator(NEES).locator('.u-over').first().boundingBox();
    await w.page.mouse.move(over.x + over.width * 0.9, over.y + over.height * 0.5);
    await w.page.waitForFunction((t) => document.querySelector(t).hasAttribute('data-hover-step'), NEES);
    const step = await num(w.page, NEES, 'data-hover-step');
    const v = await num(w.page, NEES, 'data-hover-nees');
    const [lo, hi] = (await attr(w.page, NEES, 'data-band')).split(',').map(Number);
    const inside = v >= lo && v <= hi;
    assert.equal(await attr(w.page, NEES, 'data-hover-inside'), String(inside));
    assert.equal(await shadowText(w.page, NEES, '.hover'), `step ${step}: mean NEES ${v.toFixed(2)}, ${inside ? 'inside' : 'outside'} the 40-run band`);
    await w.page.mouse.move(0, 0);
  });

  test('the y-range is the same at 4 m and 30 m; the seed and runs fields rerun', async () => {
    const ranges = [];
    for (const length of ['4', '30']) {
      await w.page.locator(NEES).locator('input[type=range]').fill(length);
      await until(w.page, NEES, 'data-loop-length', length, 120000);
      await waitRun(w.page, NEES, 'monte-carlo', ['done'], 120000);
      ranges.push(await attr(w.page, NEES, 'data-y-range'));
    }
    assert.equal(ranges[0], ranges[1]);
    await w.page.locator(NEES).getByLabel('Seed', { exact: true }).fill('5');
    await w.page.locator(NEES).getByLabel('Seed', { exact: true }).dispatchEvent('change');
    await until(w.page, NEES, 'data-seed', '5', 120000);
    await waitRun(w.page, NEES, 'monte-carlo', ['done'], 120000);
    // "Run 161": the band of half the width, drawn.
    const half = await num(w.page, NEES, 'data-runs-for-half-band');
    const [lo, hi] = (await attr(w.page, NEES, 'data-band')).split(',').map(Number);
    await clickButton(w.page, NEES, `Run ${half}`);
    await until(w.page, NEES, 'data-runs', String(half), 120000);
    await waitRun(w.page, NEES, 'monte-carlo', ['done'], 120000);
    const [lo2, hi2] = (await attr(w.page, NEES, 'data-band')).split(',').map(Number);
    assert.ok(hi2 - lo2 <= (hi - lo) / 2, `${half}-run band [${lo2}, ${hi2}] against [${lo}, ${hi}]`);
    assert.equal(await w.page.locator(NEES).getByLabel('Runs M', { exact: true }).inputValue(), String(half));
    // Beside it, the default 40 runs' band, for the comparison.
    assert.equal(await attr(w.page, NEES, 'data-reference-band'), Array.from(slam.NeesLab.meanBand(40)).join(','));
    const [r0, r1] = Array.from(slam.NeesLab.meanBand(40)).map((v) => v.toFixed(2));
    assert.ok((await shadowText(w.page, NEES, '.legend')).includes(`dotted: the 40-run band [${r0}, ${r1}]`));
    // Back to the defaults, through the fields.
    for (const [label, v] of [['Runs M', '40'], ['Seed', '1']]) {
      await w.page.locator(NEES).getByLabel(label).fill(v);
      await w.page.locator(NEES).getByLabel(label).dispatchEvent('change');
      await waitRun(w.page, NEES, 'monte-carlo', ['running'], 5000).catch(() => {});
      await waitRun(w.page, NEES, 'monte-carlo', ['done'], 120000);
    }
    await w.page.locator(NEES).locator('input[type=range]').fill('14');
    await until(w.page, NEES, 'data-loop-length', '14', 120000);
    await waitRun(w.page, NEES, 'monte-carlo', ['done'], 120000);
    assert.equal(await num(w.page, NEES, 'data-runs'), 40);
  });

  test('sweep loop lengths: renders, and its readouts are the package’s sweep', async () => {
    await w.page.locator(NEES).getByLabel('Batches', { exact: true }).selectOption('3');
    const t0 = Date.now();
    await clickButton(w.page, NEES, 'Sweep loop lengths');
    await until(w.page, NEES, 'data-sweep-state', 'done', 300000);
    const secs = (Date.now() - t0) / 1000;
    const sweep = new runs.LoopLengthSweep({ batches: 3, runs: 40, firstSeed: 1 });
    while (sweep.advance(1000000) < 1);
    const r = sweep.result();
    sweep.free();
    const shortest = await attr(w.page, NEES, 'data-sweep-shortest');
    const median = await attr(w.page, NEES, 'data-sweep-median-leaving');
    console.log(`sweep of ${await attr(w.page, NEES, 'data-sweep-lengths')} m × 3 batches in ${secs.toFixed(1)} s: shortest by the rule ${shortest} m, median curve above the band from ${median} m`);
    assert.equal(await attr(w.page, NEES, 'data-sweep-lengths'), r.points.map((p) => p.loopLengthM).join(','));
    assert.equal(shortest, r.shortestLeavingLoopM === undefined ? 'none' : String(r.shortestLeavingLoopM));
    assert.equal(median, r.medianLeavingLoopM === undefined ? 'none' : String(r.medianLeavingLoopM));
    const curve = JSON.parse(await attr(w.page, NEES, 'data-sweep'));
    for (const p of r.points) assert.equal(curve[p.loopLengthM].median, p.lastThirdMean.median, `${p.loopLengthM} m`);
    assert.notEqual(shortest, 'none', 'the sweep finds a leaving length');
    assert.match(await shadowText(w.page, NEES, '.sweep-readouts'), new RegExp(`stays out from ${shortest} m`));
    const png = await w.page.locator(`${NEES} .sweep`).screenshot();
    writeFileSync(`${outDir}/nees-sweep.png`, png);
    const s = pngStats(png, { median: [123, 63, 179], stayed: [230, 97, 1] }, 12);
    assert.ok(s.counts.median > 300 && s.counts.stayed > 200, JSON.stringify(s.counts));
  });

  test('no console error on the way', () => assert.deepEqual(w.problems, []));
});

/** The legend's swatches: each one's text and the colour it is filled with, as [r, g, b]. */
const swatches = (page, tag) =>
  page.locator(tag).evaluate((host) =>
    [...host.shadowRoot.querySelectorAll('.legend > span')].map((s) => ({
      text: s.textContent,
      rgb: getComputedStyle(s.querySelector('.sw')).backgroundColor.match(/[\d.]+/g).slice(0, 3).map(Number),
    })),
  );

describe('exercise 8 in the NEES chart', () => {
  test('comparing linearizations: the verdict and the dotted line name the filter they describe, and the dashed band’s swatch is the colour drawn', async () => {
    // The single-filter chart first: its verdict names no filter.
    if ((await attr(w.page, NEES, 'data-monte-carlo-state')) !== 'done') {
      await clickButton(w.page, NEES, 'Run Monte Carlo');
      await waitRun(w.page, NEES, 'monte-carlo', ['done'], 120000);
    }
    assert.match(await shadowText(w.page, NEES, '.rule'), /lies outside the 40-run band[^.]*\. The mean (is last inside|is never inside)/);
    await w.page.locator(NEES).getByLabel('Compare linearizations').check();
    await waitRun(w.page, NEES, 'monte-carlo', ['running'], 5000).catch(() => {});
    await waitRun(w.page, NEES, 'monte-carlo', ['done'], 180000);
    assert.equal(await attr(w.page, NEES, 'data-variants'), 'standard,firstEstimates,rightInvariant');
    const rule = await shadowText(w.page, NEES, '.rule');
    const out = await attr(w.page, NEES, 'data-stays-out');
    const last = await attr(w.page, NEES, 'data-last-inside-step');
    // data-stays-out and data-last-inside-step are the first result's: the standard filter's.
    const verdict = last === 'none' ? 'The standard EKF’s mean is never inside the band: ' : `The standard EKF’s mean is last inside at step ${last}`;
    assert.ok(rule.includes(verdict), `the verdict names its filter: ${rule}`);
    assert.ok(rule.includes(out === 'true' ? 'it stays out.' : 'it does not stay out.'), rule);
    const legend = await swatches(w.page, NEES);
    if (last !== 'none') assert.ok(legend.some((s) => s.text === `dotted: the standard EKF’s mean’s last step inside, ${last}`), legend.map((s) => s.text).join(' | '));
    // The dashed band's swatch: not the colour of any filter's curve, and on the chart in that colour.
    const half = legend.find((s) => s.text.startsWith('dashed:'));
    const curves = legend.filter((s) => s.text.startsWith('mean NEES, '));
    assert.equal(curves.length, 3, legend.map((s) => s.text).join(' | '));
    const far = (a, b) => Math.max(...a.map((v, i) => Math.abs(v - b[i]))) > 40;
    for (const c of curves) assert.ok(far(half.rgb, c.rgb), `the dashed band's swatch ${half.rgb} against ${c.text}'s ${c.rgb}`);
    const png = await w.page.locator(NEES).locator('.chart').screenshot();
    writeFileSync(`${outDir}/nees-chart-compare-exercise-8.png`, png);
    const s = pngStats(png, { half: half.rgb }, 10);
    assert.ok(s.counts.half > 300, `pixels of the dashed band's swatch colour ${half.rgb} on the chart: ${s.counts.half}`);
    await w.page.locator(NEES).getByLabel('Compare linearizations').uncheck();
    await waitRun(w.page, NEES, 'monte-carlo', ['running'], 5000).catch(() => {});
    await waitRun(w.page, NEES, 'monte-carlo', ['done'], 120000);
    assert.deepEqual(w.problems, []);
  });
});

describe('at 390 px', () => {
  test('the pool, the sweep and the scaling meter fit: nothing sticks out of its widget', async () => {
    const m = await watchedPage(browser, { viewport: { width: 390, height: 844 }, deviceScaleFactor: 2, reducedMotion: 'reduce' });
    await m.page.goto(server.url);
    for (const tag of [LAB, NEES, 'ekf-scaling-meter']) await waitState(m.page, tag, ['ready']);
    await clickButton(m.page, LAB, `Pool ${new runs.SeedPool().result().seedsTotal} seeds`);
    await clickButton(m.page, NEES, 'Run Monte Carlo');
    await m.page.locator(NEES).getByLabel('Batches', { exact: true }).selectOption('3');
    await clickButton(m.page, NEES, 'Sweep loop lengths');
    await m.page.evaluate(() => document.querySelector('ekf-scaling-meter').setAttribute('max-n', '2000'));
    await clickButton(m.page, 'ekf-scaling-meter', 'Measure');
    await until(m.page, LAB, 'data-pool-state', 'done');
    await waitRun(m.page, NEES, 'monte-carlo', ['done'], 120000);
    await until(m.page, NEES, 'data-sweep-state', 'done', 300000);
    await waitRun(m.page, 'ekf-scaling-meter', 'measurement', ['done'], 120000);
    for (const tag of [LAB, NEES, 'ekf-scaling-meter']) assert.deepEqual(await clipped(m.page, tag), [], tag);
    // The check sees a clip when there is one: the readouts kept on one line, as they were.
    await m.page.locator('ekf-scaling-meter').evaluate((host) => {
      const style = document.createElement('style');
      style.textContent = '.readouts div { white-space: nowrap !important; }';
      host.shadowRoot.append(style);
    });
    const nowrap = await clipped(m.page, 'ekf-scaling-meter');
    assert.ok(nowrap.some((c) => c.includes('Σ entries one update wrote')), `a readout on one line sticks out: ${nowrap.join(' | ')}`);
    await m.page.locator('ekf-scaling-meter').evaluate((host) => host.shadowRoot.lastElementChild.remove());
    const overflow = await m.page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    assert.ok(overflow <= 0, `page is ${overflow}px wider than the viewport`);
    writeFileSync(`${outDir}/loop-lab-pool-390.png`, await m.page.locator(`${LAB} .pool`).screenshot());
    writeFileSync(`${outDir}/nees-sweep-390.png`, await m.page.locator(`${NEES} .sweep`).screenshot());
    writeFileSync(`${outDir}/scaling-meter-390.png`, await m.page.locator('ekf-scaling-meter').screenshot());
    assert.deepEqual(m.problems, []);
    await m.context.close();
  });
});

describe('a worker dies', () => {
  test('the pool and the sweep say so over the widget, keep their button, and work once the cause is gone', async () => {
    const b = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await b.context.addInitScript(breakableWorkers);
    await b.page.goto(server.url);
    for (const tag of [LAB, NEES]) await waitState(b.page, tag, ['ready']);
    const pool = `Pool ${new runs.SeedPool().result().seedsTotal} seeds`;
    for (const [tag, button, state, words] of [
      [LAB, pool, 'data-pool-state', new RegExp(`^The seed pool stopped: its background worker failed\\.\\n+Press ${pool} to try again\\.`)],
      [NEES, 'Sweep loop lengths', 'data-sweep-state', /^The loop-length sweep stopped: its background worker failed\.\n+Press Sweep loop lengths to try again\./],
    ]) {
      if (tag === NEES) await b.page.locator(NEES).getByLabel('Batches', { exact: true }).selectOption('3');
      await b.page.evaluate(() => (window.__breakWorkers = true));
      await clickButton(b.page, tag, button);
      await until(b.page, tag, state, 'error');
      assert.equal(await attr(b.page, tag, 'data-fault'), 'worker');
      const text = await b.page.locator(tag).locator('.fault').innerText();
      assert.match(text, words);
      assert.ok(await b.page.locator(tag).getByRole('button', { name: button, exact: true }).isEnabled(), `${button} stays enabled`);
      await b.page.evaluate(() => (window.__breakWorkers = false));
      await clickButton(b.page, tag, button);
      await until(b.page, tag, state, 'done', 300000);
      assert.equal(await attr(b.page, tag, 'data-fault'), null, 'the message goes');
    }
    assert.deepEqual(b.problems.filter((p) => !p.includes('stopped: its background worker failed')), []);
    await b.context.close();
  });
});

describe('keyboard', () => {
  test('the new controls are reachable with Tab', async () => {
    const k = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await k.page.goto(server.url);
    for (const tag of [LAB, NEES]) await waitState(k.page, tag, ['ready']);
    const reached = new Set();
    for (let i = 0; i < 40; i++) {
      await k.page.keyboard.press('Tab');
      const id = await k.page.evaluate(() => {
        const host = document.activeElement;
        const inner = host?.shadowRoot?.activeElement;
        if (!inner) return null;
        return `${host.localName}: ${inner.getAttribute('aria-label') || inner.closest('label')?.textContent?.trim() || inner.textContent?.trim()}`;
      });
      if (id) reached.add(id);
    }
    const list = [...reached];
    for (const want of [
      'ekf-loop-lab: Stop at the end of lap 1',
      'ekf-loop-lab: Stop at the end of lap 2',
      'ekf-loop-lab: Pool',
      'ekf-loop-lab: Pool at the end of lap',
      'ekf-nees-chart: Runs M',
      'ekf-nees-chart: Seed',
      'ekf-nees-chart: Sweep loop lengths',
      'ekf-nees-chart: Batches',
    ])
      assert.ok(list.some((r) => r.startsWith(want)), `"${want}" never got focus; reached: ${list.join(' | ')}`);
    assert.deepEqual(k.problems, []);
    await k.context.close();
  });
});
