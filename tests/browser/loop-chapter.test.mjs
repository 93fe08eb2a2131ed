// The loop lab sets the chapter's numbers beside its own: at the end of lap 1, at its
// default seed, every readout of the lap — step, claimed map σ, map RMSE and their ratio —
// carries the chapter's value (the package's chapterNumbers(), the figure table's F1
// targets), and ours lie in the chapter's ranges or, where the calibrated world misses a
// range, on that number's lesson's floor, for the honest and the diagonal-only filter
// alike; the lap's announcement says the chapter's numbers too.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { slam } from '../node/load.mjs';
import { chapterSession, clickButton, num, settled, shadowText, waitState, watchedPage } from './harness.mjs';

let w;

chapterSession(async ({ browser, url }) => {
  w = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
  await w.page.goto(url);
  await waitState(w.page, LAB, ['ready', 'idle']);
});

const LAB = 'ekf-loop-lab';

/** metres() of web/src/ui.ts, for the numbers the page prints. */
// v in the unit the widget shows a length like `like` in.
const inUnitOf = (v, like) => (Math.abs(like) < 0.01 ? `${(v * 1000).toFixed(1)} mm` : Math.abs(like) < 1 ? `${(v * 100).toFixed(1)} cm` : `${v.toFixed(2)} m`);
const metres = (v) => inUnitOf(v, v);
const inside = (p, x) => p.lo <= x && x <= p.hi;
const onFloor = (p, x) => p.floorLo <= x && x <= p.floorHi;

test('at the end of lap 1 the readouts carry the chapter’s numbers, and ours lie in its ranges or on their floors', async () => {
  const chapter = slam.chapterNumbers();
  const page = w.page;
  await page.evaluate((t) => document.querySelector(t).setAttribute('speed', '50'), LAB);
  await page.evaluate(() => {
    window.__said = [];
    const host = document.querySelector('ekf-loop-lab');
    const live = host.shadowRoot.querySelector('[aria-live]');
    new MutationObserver(() => window.__said.push(live.textContent)).observe(live, { childList: true, characterData: true, subtree: true });
  });
  await clickButton(page, LAB, 'Play');
  await page.waitForFunction((t) => document.querySelector(t).getAttribute('data-playing') === 'false', LAB, { timeout: 60000 });
  await settled(page, LAB);
  const lap = await num(page, LAB, 'data-steps-per-lap');
  assert.equal(await num(page, LAB, 'data-step'), lap, 'play stops at the end of lap 1');
  assert.equal(await num(page, LAB, 'data-chapter-lap-steps'), chapter.lapSteps.chapter);
  assert.ok(inside(chapter.lapSteps, lap), `a lap of ${lap} steps`);
  for (const [ablated, printed] of [
    [false, chapter.honest],
    [true, chapter.ablated],
  ]) {
    if (ablated) {
      await page.locator(LAB).getByLabel('Diagonal only', { exact: false }).check();
      await page.waitForFunction((t) => document.querySelector(t).getAttribute('data-diagonal-only') === 'true', LAB);
      await settled(page, LAB);
    }
    const ours = { claimed: await num(page, LAB, 'data-claimed-sigma'), rmse: await num(page, LAB, 'data-map-rmse'), ratio: await num(page, LAB, 'data-ratio') };
    assert.deepEqual(
      [await num(page, LAB, 'data-chapter-claimed-sigma'), await num(page, LAB, 'data-chapter-map-rmse'), await num(page, LAB, 'data-chapter-ratio')],
      [printed.claimedSigmaM.chapter, printed.mapRmseM.chapter, printed.ratio.chapter],
    );
    assert.ok(onFloor(printed.claimedSigmaM, ours.claimed), `claimed ${ours.claimed}`);
    assert.ok(onFloor(printed.mapRmseM, ours.rmse), `RMSE ${ours.rmse}`);
    assert.ok(onFloor(printed.ratio, ours.ratio), `ratio ${ours.ratio}`);
    const text = await shadowText(page, LAB, '.readouts');
    // The chapter's claim in the unit ours is shown in.
    assert.ok(text.includes(`claimed map σ ${metres(ours.claimed)} · chapter ${inUnitOf(printed.claimedSigmaM.chapter, ours.claimed)}`), text);
    // Where the diagonal-only numbers fall short of the ranges the chapter's words stand
    // for, a note says what the chapter prints and that the lesson is the same, with our
    // ratio; the honest filter's need none.
    const asPrinted = chapter.ablatedAsPrinted;
    const claimShort = ablated && ours.claimed > asPrinted.claimedSigmaM.hi;
    const ratioShort = ablated && ours.ratio < asPrinted.ratio.lo;
    assert.equal(text.includes('no such apartment takes the diagonal-only filter that far'), claimShort || ratioShort, text);
    assert.equal(text.includes(`its map is wrong by ${ours.ratio.toFixed(1)}× what it claims`), claimShort || ratioShort, text);
    assert.equal(text.includes(`a claim of about ${inUnitOf(asPrinted.claimedSigmaM.chapter, ours.claimed).replace(/\.0 /, ' ')}`), claimShort, text);
    assert.equal(text.includes(`“a hundredfold lie” (${asPrinted.ratio.chapter.toFixed(0)}×)`), ratioShort, text);
    assert.ok(text.includes(`actual map RMSE ${metres(ours.rmse)} · chapter ${metres(printed.mapRmseM.chapter)}`), text);
    assert.ok(text.includes(`(end of lap 1) · chapter ${chapter.lapSteps.chapter}`), text);
    const said = await page.evaluate(() => window.__said.join('|'));
    assert.ok(said.includes(`claimed map σ ${metres(ours.claimed)} (the chapter: ${metres(printed.claimedSigmaM.chapter)})`), said);
  }
  await page.locator(LAB).getByLabel('Diagonal only', { exact: false }).uncheck();
  await settled(page, LAB);
  // Elsewhere than the end of lap 1 the readouts are ours alone.
  await clickButton(page, LAB, 'Reset');
  await settled(page, LAB);
  assert.ok(!(await shadowText(page, LAB, '.readouts')).includes('chapter'), 'no chapter number at step 0');
});
