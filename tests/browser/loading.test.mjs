// A lighter page load: the UTIAS export is fetched only when the real-data widget comes
// near the viewport (and at once when the page opens scrolled to it), no widget waits for
// another's data, and the wasm binary is fetched once per page however many widgets and
// workers use it.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { chapterSession, clickButton, settled, waitRun, waitState, watchedPage } from './harness.mjs';

const EXPORT = /\/data\/utias-compact\.json$/;
const OTHERS = ['ekf-loop-lab', 'ekf-nees-chart', 'ekf-scaling-meter', 'ekf-poisoned-web'];

const chapter = chapterSession();

/** A page that records the URLs it requests. */
async function recordingPage(viewport = { width: 1280, height: 900 }) {
  const w = await watchedPage(chapter.browser, { viewport, reducedMotion: 'reduce' });
  w.requests = [];
  w.page.on('request', (r) => w.requests.push(r.url()));
  return w;
}

describe('the UTIAS export', () => {
  test('a load of the page top does not request it; scrolling to the widget does', async () => {
    const w = await recordingPage();
    await w.page.goto(chapter.url);
    for (const tag of OTHERS) await waitState(w.page, tag, ['ready']);
    assert.equal(await w.page.getAttribute('ekf-real-data', 'data-state'), 'deferred');
    // Settle a while: nothing on the top of the page asks for the export.
    await w.page.waitForTimeout(1000);
    assert.deepEqual(w.requests.filter((u) => EXPORT.test(new URL(u).pathname)), []);
    const box = await w.page.locator('ekf-real-data').boundingBox();
    console.log(`the real-data widget starts ${box.y.toFixed(0)} px down a 900 px viewport`);
    assert.match(await w.page.locator('ekf-real-data').evaluate((h) => h.shadowRoot.querySelector('.pending').textContent), /loads when this widget comes into view/);
    const asked = w.page.waitForRequest((r) => EXPORT.test(new URL(r.url()).pathname));
    await w.page.locator('ekf-real-data').scrollIntoViewIfNeeded();
    await asked;
    await waitState(w.page, 'ekf-real-data', ['ready']);
    await clickButton(w.page, 'ekf-real-data', '+60 s');
    assert.equal(w.requests.filter((u) => EXPORT.test(new URL(u).pathname)).length, 1);
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });

  test('opened scrolled to it (#real-data), the widget loads it at once', async () => {
    const w = await recordingPage();
    await w.page.goto(`${chapter.url}#real-data`);
    await waitState(w.page, 'ekf-real-data', ['ready']);
    assert.equal(w.requests.filter((u) => EXPORT.test(new URL(u).pathname)).length, 1);
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });

  test('no widget waits for it: with the export held back the others are ready and work', async () => {
    const w = await recordingPage();
    let release;
    const held = new Promise((r) => (release = r));
    await w.context.route(EXPORT, async (route) => {
      await held;
      await route.continue();
    });
    await w.page.goto(`${chapter.url}#real-data`);
    await w.page.waitForFunction(() => document.querySelector('ekf-real-data').getAttribute('data-state') === 'loading');
    for (const tag of OTHERS) await waitState(w.page, tag, ['ready']);
    await w.page.locator('ekf-loop-lab').scrollIntoViewIfNeeded();
    await clickButton(w.page, 'ekf-loop-lab', '+100 steps');
    await settled(w.page, 'ekf-loop-lab');
    assert.equal(await w.page.getAttribute('ekf-loop-lab', 'data-step'), '100');
    assert.equal(await w.page.getAttribute('ekf-real-data', 'data-state'), 'loading');
    release();
    await waitState(w.page, 'ekf-real-data', ['ready']);
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });
});

describe('the wasm binaries', () => {
  test('each is fetched once for every widget and worker of the page, the runs module only when asked for; the worker script once, with the first job', async () => {
    const w = await recordingPage();
    const binaries = () =>
      w.requests.filter((u) => new URL(u).pathname.endsWith('.wasm')).map((u) => new URL(u).pathname.replace(/-[\w-]{8}\.wasm$/, '.wasm'));
    await w.page.goto(chapter.url);
    for (const tag of ['ekf-loop-lab', 'ekf-poisoned-web']) await waitState(w.page, tag, ['ready']);
    // At the top of the page: the main module only (the real-data widget waits off screen).
    assert.deepEqual(binaries(), ['/assets/ekf_slam_bg.wasm']);
    await w.page.evaluate(() => document.querySelector('ekf-real-data').scrollIntoView());
    await waitState(w.page, 'ekf-real-data', ['ready']);
    await w.page.evaluate(() => {
      document.querySelector('ekf-nees-chart').setAttribute('runs', '4');
      document.querySelector('ekf-scaling-meter').setAttribute('max-n', '20');
    });
    await clickButton(w.page, 'ekf-nees-chart', 'Run Monte Carlo');
    await waitRun(w.page, 'ekf-nees-chart', 'monte-carlo', ['done'], 60000);
    await clickButton(w.page, 'ekf-scaling-meter', 'Measure');
    await waitRun(w.page, 'ekf-scaling-meter', 'measurement', ['done'], 60000);
    // The real-data widget and the runs module's jobs share one fetch of it.
    await clickButton(w.page, 'ekf-poisoned-web', 'Sweep gates');
    await w.page.waitForFunction(() => document.querySelector('ekf-poisoned-web').getAttribute('data-gate-sweep-state') === 'running', null, { timeout: 30000 });
    assert.deepEqual(binaries().sort(), ['/assets/ekf_slam_bg.wasm', '/assets/ekf_slam_runs_bg.wasm']);
    // The workers start from a Blob URL made from the worker's script, a module of the
    // bundle fetched once, with the first job.
    const worker = w.requests.filter((u) => /worker/i.test(u) && !u.startsWith('blob:'));
    assert.deepEqual(worker.map((u) => new URL(u).pathname.replace(/-[\w-]{8}\.js$/, '.js')), ['/chunks/worker-source.js']);
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });
});
