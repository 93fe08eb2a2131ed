// Faults on the page are explained: with the wasm binary missing, the UTIAS export missing
// or damaged, a worker that dies, or the page opened as a file, each affected widget
// shows one short message over its drawing that says what the reader can do, disables
// the controls that cannot work, clears a stale status, replaces its message on a
// repeated failure, and the other widgets keep working.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { chromium } from 'playwright-core';
import { breakableWorkers, chapterSession, clickButton, launch, num, root, settled, shadowText, waitRun, waitState, watchedPage } from './harness.mjs';

const WIDGETS = ['ekf-loop-lab', 'ekf-nees-chart', 'ekf-scaling-meter', 'ekf-poisoned-web', 'ekf-real-data'];
const EXPORT = readFileSync(`${root}web/dist/data/utias-compact.json`, 'utf8');

const chapter = chapterSession();

/** The fault a widget shows: how many overlays, whether one is visible, its text, and
 * its controls' disabled states by label. */
const faultOf = (page, tag) =>
  page.locator(tag).evaluate((host) => {
    const r = host.shadowRoot;
    const overlays = [...r.querySelectorAll('.fault')];
    const shown = overlays.filter((o) => !o.hidden);
    const controls = {};
    for (const c of r.querySelectorAll('button, input, select')) {
      const name = c.closest('label')?.firstChild?.textContent?.trim() || c.getAttribute('aria-label') || c.textContent.trim();
      controls[name] = c.disabled;
    }
    // The overlay lies over the drawing: the stage holds it and something drawn.
    const stage = shown[0]?.closest('.stage');
    return {
      overlays: overlays.length,
      shown: shown.length,
      text: shown[0]?.innerText ?? '',
      overDrawing: !!stage?.querySelector('canvas, .chart') || stage?.classList.contains('placeholder'),
      box: shown[0] ? shown[0].getBoundingClientRect().height : 0,
      controls,
      fault: host.getAttribute('data-fault'),
      state: host.getAttribute('data-state'),
    };
  });

/** Serves the export through `body` (a string, or null for 404) unless the URL has `?ok`. */
async function routeExport(context, body) {
  await context.route(
    (url) => url.pathname.endsWith('/data/utias-compact.json') && !url.search.includes('ok'),
    (route) => (body === null ? route.fulfill({ status: 404, body: 'not found' }) : route.fulfill({ status: 200, contentType: 'application/json', body })),
  );
}

/** Problems other than the ones the fault under test makes (its HTTP status, the
 * widgets' console.error of it). */
const unexpected = (problems, ...expected) => problems.filter((p) => !expected.some((e) => p.includes(e)));

describe('the wasm binary is missing', () => {
  test('every widget says so over its drawing at load, with its controls disabled; nothing appends on a retry', async () => {
    const w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await w.context.route('**/*.wasm', (r) => r.fulfill({ status: 404, body: 'not found' }));
    await w.page.goto(chapter.url);
    for (const tag of WIDGETS) {
      // The real-data widget asks for its module (the package's runs module) only when it
      // comes near the viewport, with its export.
      if (tag === 'ekf-real-data') {
        assert.equal((await faultOf(w.page, tag)).state, 'deferred');
        await w.page.evaluate((t) => document.querySelector(t).scrollIntoView(), tag);
      }
      await waitState(w.page, tag, ['error']).catch(() => {});
      const f = await faultOf(w.page, tag);
      assert.equal(f.state, 'error', tag);
      assert.equal(f.fault, 'wasm', tag);
      assert.equal(f.shown, 1, `${tag}: ${f.shown} messages`);
      const what = tag === 'ekf-real-data' ? 'The exercises’ long runs and the real-data replay could not be loaded.' : 'The filter could not be loaded.';
      assert.ok(f.text.startsWith(`${what}\n`), `${tag}: ${f.text}`);
      assert.match(f.text, /\n+Reload the page\. If this keeps happening, tell the page’s author/, tag);
      const binary = tag === 'ekf-real-data' ? /ekf_slam_runs_bg.*\.wasm: the server answered HTTP 404/ : /ekf_slam_bg.*\.wasm: the server answered HTTP 404/;
      assert.match(f.text, binary, tag);
      assert.ok(f.overDrawing && f.box > 100, `${tag}: the message is not over the drawing (${f.box} px)`);
      const enabled = Object.entries(f.controls).filter(([, d]) => !d).map(([n]) => n);
      assert.deepEqual(enabled, [], `${tag}: controls still enabled`);
    }
    // The NEES chart fails at load, not only once Run is clicked, and its status is empty.
    assert.equal(await shadowText(w.page, 'ekf-nees-chart', '.controls .note'), '');
    // A setting changed after the failure changes nothing and adds no second message.
    await w.page.evaluate(() => document.querySelector('ekf-nees-chart').setAttribute('straight-length-m', '20'));
    await w.page.waitForTimeout(200);
    assert.equal((await faultOf(w.page, 'ekf-nees-chart')).overlays, 1);
    await w.page.screenshot({ path: `${root}test-output/fault-wasm.png`, fullPage: true });
    assert.deepEqual(unexpected(w.problems, 'HTTP 404', 'status of 404', 'The filter could not be loaded.', 'could not be loaded.'), []);
    await w.context.close();
  });
});

describe('the UTIAS export', () => {
  test('missing: the real-data widget says so over its map, disables its controls, clears its status; the others keep working', async () => {
    const w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await routeExport(w.context, null);
    await w.page.goto(`${chapter.url}#real-data`);
    const el = 'ekf-real-data';
    await waitState(w.page, el, ['error']).catch(() => {});
    const f = await faultOf(w.page, el);
    assert.equal(f.fault, 'data');
    assert.equal(f.shown, 1);
    assert.match(f.text, /^The recorded run could not be loaded\.\n+Reload the page\./);
    assert.match(f.text, /utias-compact\.json: the server answered HTTP 404/);
    assert.ok(f.overDrawing && f.box > 100, `the message is not over the map (${f.box} px)`);
    for (const name of ['Play', '+60 s', 'Run to the end', 'Reset', 'Speed', 'Correspondences'])
      assert.equal(f.controls[name], true, `${name} is not disabled`);
    assert.doesNotMatch(await shadowText(w.page, el), /loading the recorded run/);
    // The other widgets do not wait for it and work.
    for (const tag of ['ekf-loop-lab', 'ekf-poisoned-web']) {
      await waitState(w.page, tag, ['ready']);
      await clickButton(w.page, tag, '+100 steps');
      await settled(w.page, tag);
      assert.equal(await num(w.page, tag, 'data-step'), 100, tag);
    }
    // A second failure (another src, missing too) replaces the message.
    const other = new URL('data/missing-run.json', chapter.url).href;
    await w.page.evaluate((src) => document.querySelector('ekf-real-data').setAttribute('src', src), other);
    await w.page.waitForFunction((src) => document.querySelector('ekf-real-data').getAttribute('data-error')?.startsWith(src), other);
    const again = await faultOf(w.page, el);
    assert.equal(again.overlays, 1);
    assert.equal(again.shown, 1);
    // (vite preview answers an unknown path with the page itself.)
    assert.match(again.text, /missing-run\.json: the server answered (HTTP 404|with a web page, not the file)/);
    assert.doesNotMatch(again.text, /utias-compact/);
    // A src that loads takes the message away and gives the controls back.
    await w.page.evaluate(() => document.querySelector('ekf-real-data').setAttribute('src', 'data/utias-compact.json?ok'));
    await waitState(w.page, el, ['ready']);
    const fixed = await faultOf(w.page, el);
    assert.equal(fixed.shown, 0);
    assert.equal(fixed.fault, null);
    assert.equal(fixed.controls.Play, false);
    await clickButton(w.page, el, '+60 s');
    await settled(w.page, el);
    assert.ok((await num(w.page, el, 'data-t')) >= 60);
    await w.page.locator(el).screenshot({ path: `${root}test-output/fault-export-missing.png` });
    assert.deepEqual(unexpected(w.problems, 'HTTP 404', 'status of 404', 'The recorded run could not be loaded.'), []);
    await w.context.close();
  });

  for (const [what, body] of [
    ['truncated', EXPORT.slice(0, Math.floor(EXPORT.length / 2))],
    ['with a field renamed', EXPORT.replace('"', '"x')],
    ['not JSON at all', '<!doctype html><title>404</title>'],
  ]) {
    test(`damaged (${what}): the message says the file is damaged and what the filter refused`, async () => {
      const w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
      await routeExport(w.context, body);
      await w.page.goto(chapter.url);
      const el = 'ekf-real-data';
      await w.page.locator(el).scrollIntoViewIfNeeded();
      await waitState(w.page, el, ['error']).catch(() => {});
      const f = await faultOf(w.page, el);
      assert.equal(f.fault, 'data');
      assert.equal(f.shown, 1);
      assert.match(f.text, /^The recorded run’s file is damaged, so it cannot be replayed\.\n+Reload the page\./);
      // The detail is the package's own error, after the URL.
      const detail = await w.page.getAttribute(el, 'data-error');
      assert.match(detail, /utias-compact\.json: \S/);
      console.log(`export ${what}: ${detail}`);
      for (const name of ['Play', '+60 s', 'Run to the end', 'Reset', 'Correspondences']) assert.equal(f.controls[name], true, name);
      await waitState(w.page, 'ekf-loop-lab', ['ready']);
      assert.deepEqual(unexpected(w.problems, 'The recorded run’s file is damaged'), []);
      await w.context.close();
    });
  }
});

describe('a worker dies', () => {
  test('the NEES chart and the scaling meter say so, keep their retry, replace the message on a second failure and recover', async () => {
    const w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await w.context.addInitScript(breakableWorkers);
    await w.page.goto(chapter.url);
    for (const [tag, button, words] of [
      ['ekf-nees-chart', 'Run Monte Carlo', /^The Monte Carlo stopped: its background worker failed\.\n+Press Run Monte Carlo to try again\./],
      ['ekf-scaling-meter', 'Measure', /^The measurement stopped: its background worker failed\.\n+Press Measure to try again\./],
    ]) {
      await waitState(w.page, tag, ['ready']);
      if (tag === 'ekf-nees-chart') await w.page.evaluate((t) => document.querySelector(t).setAttribute('runs', '4'), tag);
      for (let attempt = 0; attempt < 2; attempt++) {
        await clickButton(w.page, tag, button);
        await waitState(w.page, tag, ['error']).catch(() => {});
        const f = await faultOf(w.page, tag);
        assert.equal(f.fault, 'worker', tag);
        assert.equal(f.overlays, 1, `${tag}, attempt ${attempt}: ${f.overlays} messages`);
        assert.equal(f.shown, 1);
        assert.match(f.text, words);
        assert.match(f.text, /simulated crash/);
        assert.equal(f.controls[button], false, `${tag}: ${button} must stay enabled`);
        // No stale "running …" / "measuring N = …".
        assert.doesNotMatch(await shadowText(w.page, tag, '.controls'), /running|measuring/);
      }
      // The cause gone, the retry works and the message goes.
      await w.page.evaluate(() => (window.__breakWorkers = false));
      if (tag === 'ekf-scaling-meter') await w.page.evaluate((t) => document.querySelector(t).setAttribute('max-n', '20'), tag);
      await clickButton(w.page, tag, button);
      await waitRun(w.page, tag, tag === 'ekf-nees-chart' ? 'monte-carlo' : 'measurement', ['done'], 60000);
      assert.equal((await faultOf(w.page, tag)).shown, 0);
      await w.page.evaluate(() => (window.__breakWorkers = true));
    }
    assert.deepEqual(unexpected(w.problems, 'stopped: its background worker failed'), []);
    await w.context.close();
  });
});

describe('the page opened as a file', () => {
  const page = `file://${root}web/dist/index.html`;

  test('each widget says the page must be served over http, and what to run', async () => {
    // Chromium refuses module scripts from file:// URLs: the page's classic script speaks.
    const w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await w.page.goto(page);
    for (const tag of WIDGETS) {
      const text = await w.page.locator(tag).innerText();
      assert.match(text, /cannot run from a page opened as a file/, tag);
      assert.match(text, /served over http/, tag);
      assert.match(text, /python3 -m http\.server/, tag);
      assert.match(text, /bash scripts\/start\.sh/, tag);
      assert.ok(await w.page.locator(tag).locator('.ekf-file-note').isVisible(), tag);
    }
    await w.context.close();
  });

  test('where a browser does run the module from a file, the widgets say so themselves', async () => {
    const lax = await chromium.launch({
      executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--allow-file-access-from-files'],
    });
    try {
      const p = await lax.newPage({ viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
      await p.goto(page);
      for (const tag of WIDGETS) {
        // The real-data widget loads its module when it comes near the viewport.
        if (tag === 'ekf-real-data') await p.evaluate((t) => document.querySelector(t).scrollIntoView(), tag);
        await waitState(p, tag, ['error']).catch(() => {});
        const f = await faultOf(p, tag);
        assert.equal(f.fault, 'file', tag);
        assert.equal(f.shown, 1, tag);
        assert.match(f.text, /^This page was opened as a file, and the widgets need it served over http\./, tag);
        assert.match(f.text, /python3 -m http\.server/, tag);
        // The page's own note is hidden under the element's shadow root.
        assert.equal(await p.locator(tag).locator('.ekf-file-note').isVisible(), false, tag);
      }
    } finally {
      await lax.close();
    }
  });
});
