// <ekf-figures>: the chapter's figure table computed in the page's worker by the same
// Rust code as the README's. In CI the quick setting (fewer batches: ~30 s here) runs to
// the end: every row of the README's table appears, in its order, each saying it is
// quick, with the pass count the rows show, and the rows the quick setting computes at
// the README's sizes (F1–F3, F6) print the README's numbers. It runs on 3 workers (the page
// is told the machine has 8 cores), and every row is the one-worker table's, computed
// again by the package in Node. The full table (a minute or more on a loaded machine) runs
// with EKF_FIGURES_FULL=1: it ends as the README does — the same rows passing — with every
// value the README's, digit for digit.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { breakableWorkers, clickButton, launch, num, outDir, root, shadowText, startServer, waitRun, waitState, watchedPage } from './harness.mjs';
import { runs } from '../node/load.mjs';

const el = 'ekf-figures';
const full = process.env.EKF_FIGURES_FULL === '1';

/** The README's figure table: its rows and its pass count. */
function readme() {
  const text = readFileSync(`${root}README.md`, 'utf8');
  const section = text.slice(text.indexOf('<!-- BEGIN figures -->'), text.indexOf('<!-- END figures -->'));
  const [, passed, total] = section.match(/\*\*(\d+) of (\d+) rows pass\.\*\*/);
  const rows = section
    .split('\n')
    .filter((l) => /^\| F\d /.test(l))
    .map((l) => {
      const c = l.split(/(?<!\\)\|/).slice(1, -1).map((s) => s.trim().replaceAll('\\|', '|'));
      return { figure: c[0], quantity: c[1], chapter: c[2], ours: c[3], target: c[4], pass: c[5] === 'pass' };
    });
  return { rows, passed: Number(passed), total: Number(total) };
}

/** The rows the widget shows, cell by cell. */
const shownRows = (page) =>
  page.locator(el).evaluate((host) =>
    [...host.shadowRoot.querySelectorAll('tbody tr[data-figure]')].map((tr) => {
      const td = [...tr.children];
      return {
        figure: td[0].textContent,
        quantity: td[1].textContent,
        chapter: td[2].textContent,
        ours: td[3].firstChild.textContent,
        quick: td[3].querySelector('.quicktag') !== null,
        target: td[4].textContent,
        pass: td[5].textContent === 'pass',
        dataPass: tr.getAttribute('data-pass') === 'true',
      };
    }),
  );

let server;
let browser;
let w;

before(async () => {
  server = await startServer();
  browser = await launch();
  w = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
  // More cores than this machine has, so that the table can run on 3 workers.
  await w.context.addInitScript(() => Object.defineProperty(Navigator.prototype, 'hardwareConcurrency', { get: () => 8 }));
  await w.page.goto(server.url);
  await w.page.locator(el).scrollIntoViewIfNeeded();
  await waitState(w.page, el, ['ready']);
});

after(async () => {
  await browser?.close();
  await server?.close();
});

describe('the figure table in the browser', () => {
  test(`${full ? 'the full table ends as the README does: its pass count, every value the README’s' : 'the quick table fills the README’s rows figure by figure, says it is quick, and counts its passes'}`, async () => {
    const want = readme();
    // Before the first run a line says the table waits to be started; the rule for a pass
    // is not shown before there is a pass count.
    const visible = (sel) => w.page.locator(el).evaluate((host, s) => host.shadowRoot.querySelector(s)?.checkVisibility() ?? false, sel);
    assert.equal(await w.page.getAttribute(el, 'data-rows-done'), null, 'no row before the first run');
    assert.ok(await visible('p.idle'), 'the idle line shows');
    assert.match(await shadowText(w.page, el, 'p.idle'), /^Nothing is computed until you press Compute the table\./);
    assert.equal(await visible('p.pass-rule'), false);
    const quickBox = w.page.locator(el).getByLabel('Quick (fewer batches)');
    if (!full) await quickBox.check();
    await w.page.evaluate((s) => document.querySelector(s).setAttribute('workers', '3'), el);
    const t0 = Date.now();
    // The table's ekf-run-done event, heard on the document: it carries the rows shown.
    const heard = w.page.evaluate(
      () =>
        new Promise((resolve) =>
          document.addEventListener('ekf-run-done', (e) => e.detail.run === 'figures' && resolve({ result: e.detail.result, pool: e.detail.pool, sameAsProperty: e.target.figuresResult === e.detail.result })),
        ),
    );
    await clickButton(w.page, el, 'Compute the table');
    await waitState(w.page, el, ['running']);
    assert.equal(await w.page.getAttribute(el, 'data-quick'), String(!full));
    assert.equal(await visible('p.idle'), false, 'the idle line goes once the table starts');
    // Rows appear figure by figure, before the table is done, with the figure under way named.
    await w.page.waitForFunction((s) => Number(document.querySelector(s).getAttribute('data-rows-done')) > 0, el, { timeout: 60000, polling: 50 });
    const [current, pending] = await w.page.locator(el).evaluate((host) => [
      host.getAttribute('data-current-figure'),
      host.shadowRoot.querySelector('tr.pending')?.innerText,
    ]);
    assert.match(current ?? '', /^F[2-7]$/);
    assert.match(pending ?? '', new RegExp(`^${current}\\s+computing… \\d+% of this figure$`));
    assert.match(await shadowText(w.page, el, '.controls'), /\d+% in \d+ (s|min)/);
    await waitRun(w.page, el, 'figures', ['done'], full ? 900000 : 600000);
    const secs = (Date.now() - t0) / 1000;
    const rows = await shownRows(w.page);
    const passed = await num(w.page, el, 'data-rows-passed');
    const total = await num(w.page, el, 'data-rows-total');
    const event = await heard;
    assert.equal(event.sameAsProperty, true);
    assert.equal(event.pool.workers, 3, 'the table ran on 3 workers');
    assert.equal(await w.page.getAttribute(el, 'data-figures-workers'), '3');
    assert.match(await shadowText(w.page, el, '.controls'), /done in [\d.]+ (ms|s) on 3 workers/);
    assert.deepEqual([event.result.rowsPassed, event.result.rowsTotal, event.result.quick], [passed, total, !full]);
    assert.deepEqual(event.result.rows.map((r) => [r.figure, r.ours, r.pass]), rows.map((r) => [r.figure, r.ours, r.pass]));
    console.log(
      `figure table (${full ? 'full' : 'quick'}) in ${secs.toFixed(1)} s, ${await w.page.getAttribute(el, 'data-figures-seconds')} s by the widget; ` +
        `per figure ${await w.page.getAttribute(el, 'data-figure-seconds')}; ${passed} of ${total} rows pass` +
        rows.filter((r) => !r.pass).map((r) => `\n  fails: ${r.figure} ${r.quantity}: ${r.ours} (target ${r.target})`).join(''),
    );
    writeFileSync(`${outDir}/figures-${full ? 'full' : 'quick'}.png`, await w.page.locator(el).screenshot());
    assert.equal(total, want.total, 'the README’s row count');
    assert.equal(rows.length, total);
    assert.deepEqual(rows.map((r) => r.figure), want.rows.map((r) => r.figure), 'the README’s rows, in its order');
    // The quick setting names its own sizes in a quantity or two ("3 seeds").
    if (full) assert.deepEqual(rows.map((r) => r.quantity), want.rows.map((r) => r.quantity));
    assert.deepEqual(rows.map((r) => r.chapter), want.rows.map((r) => r.chapter), 'the chapter’s value beside each');
    assert.equal(passed, rows.filter((r) => r.pass).length, 'the count is the rows’');
    for (const r of rows) {
      assert.equal(r.dataPass, r.pass);
      assert.equal(r.quick, !full, `${r.figure} ${r.quantity}: says whether it is quick`);
    }
    const verdict = await shadowText(w.page, el, '.verdict');
    // Beside the pass count, what a pass is: the target column met, not the chapter's number.
    assert.ok(await visible('p.pass-rule'));
    assert.match(await shadowText(w.page, el, 'p.pass-rule'), /^A row passes when our value shows the chapter’s lesson — it meets the row’s target column — not when it reproduces the chapter’s number/);
    // Which is what the rows show: a passing row whose value differs from the chapter's.
    assert.ok(rows.some((r) => r.pass && r.ours !== r.chapter), 'some row passes without reproducing the chapter’s number');
    if (full) {
      assert.equal(verdict, `${want.passed} of ${want.total} rows pass.`);
      assert.equal(passed, want.passed, 'the README’s pass count');
      for (const [i, r] of rows.entries()) {
        assert.equal(r.ours, want.rows[i].ours, `${r.figure} ${r.quantity}`);
        assert.equal(r.target, want.rows[i].target, `${r.figure} ${r.quantity}`);
        assert.equal(r.pass, want.rows[i].pass, `${r.figure} ${r.quantity}`);
      }
    } else {
      assert.equal(verdict, `${passed} of ${total} rows pass at the quick setting (fewer batches: not the full table’s numbers).`);
      // A quick row that misses its target is explained, and the full table named as the verdict.
      const note = await shadowText(w.page, el, 'p.compare');
      if (passed < total) assert.match(note, /can miss it by chance .* run the full table for the verdict\.$/);
      else assert.doesNotMatch(note, /by chance/);
      // Merged from 3 workers, the one-worker table's rows: the package's FigureTable in Node.
      const table = new runs.FigureTable({ quick: true });
      while (!table.isDone) table.advance(1e6);
      const one = table.rows();
      table.free();
      assert.deepEqual(rows.map((r) => [r.figure, r.quantity, r.ours, r.target, r.pass]), one.map((r) => [r.figure, r.quantity, r.ours, r.target, r.pass]));
      // F1–F3 and F6 run at the README's sizes in the quick setting too.
      const same = rows.filter((r) => ['F1', 'F2', 'F3', 'F6'].includes(r.figure));
      assert.ok(same.length >= 4);
      for (const r of same) {
        const readmeRow = want.rows.find((x) => x.quantity === r.quantity);
        assert.equal(r.ours, readmeRow.ours, `${r.figure} ${r.quantity}`);
        assert.equal(r.pass, readmeRow.pass);
      }
    }
    assert.match(await shadowText(w.page, el, '[aria-live]'), /^Figure table done in .*rows pass/);
  });

  test('at 390 px the table becomes cards that fit', async () => {
    await w.page.setViewportSize({ width: 390, height: 844 });
    await w.page.waitForFunction((s) => document.querySelector(s).classList.contains('narrow'), el);
    const over = await w.page.locator(el).evaluate((host) => {
      const box = host.getBoundingClientRect();
      return [...host.shadowRoot.querySelectorAll('td, .verdict, .controls')]
        .filter((e) => e.getBoundingClientRect().right > box.right + 0.5 || e.scrollWidth > e.clientWidth + 1)
        .map((e) => e.textContent.slice(0, 40));
    });
    assert.deepEqual(over, []);
    writeFileSync(`${outDir}/figures-390.png`, await w.page.locator(el).screenshot());
    await w.page.setViewportSize({ width: 1280, height: 900 });
  });

  test('no console error on the way', () => assert.deepEqual(w.problems, []));
});

const faultText = (page) => page.locator(el).evaluate((host) => host.shadowRoot.querySelector('.fault:not([hidden])')?.innerText ?? '');
const disabled = (page) =>
  page.locator(el).evaluate((host) => Object.fromEntries([...host.shadowRoot.querySelectorAll('button, input')].map((c) => [c.closest('label')?.textContent.trim() || c.textContent.trim(), c.disabled])));

describe('faults', () => {
  test('the wasm binary missing: the table says so over itself at load, every control disabled', async () => {
    const f = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await f.context.route('**/*.wasm', (r) => r.fulfill({ status: 404, body: 'not found' }));
    await f.page.goto(server.url);
    await waitState(f.page, el, ['error']).catch(() => {});
    assert.equal(await f.page.getAttribute(el, 'data-fault'), 'wasm');
    assert.match(await faultText(f.page), /^The filter could not be loaded\.\n+Reload the page\./);
    assert.deepEqual(Object.values(await disabled(f.page)), [true, true, true]);
    await f.context.close();
  });

  test('the page opened as a file: the table says the page must be served over http', async () => {
    const f = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await f.page.goto(`file://${root}web/dist/index.html`);
    const text = await f.page.locator(el).innerText();
    assert.match(text, /cannot run from a page opened as a file/);
    assert.match(text, /bash scripts\/start\.sh/);
    await f.context.close();
  });

  test('workers that die: the table says so once, keeps Compute and Quick; the retry clears it, and Stop ends every worker', async () => {
    const f = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    // A pool of 4 (the page is told the machine has 8 cores): all 4 die, one fault is shown.
    await f.context.addInitScript(() => Object.defineProperty(Navigator.prototype, 'hardwareConcurrency', { get: () => 8 }));
    await f.context.addInitScript(breakableWorkers);
    await f.page.goto(server.url);
    await waitState(f.page, el, ['ready']);
    await f.page.evaluate((s) => {
      const e = document.querySelector(s);
      e.setAttribute('workers', '4');
      window.__faults = 0;
      e.addEventListener('ekf-fault', () => window.__faults++);
    }, el);
    await clickButton(f.page, el, 'Compute the table');
    await waitState(f.page, el, ['error']).catch(() => {});
    assert.equal(await f.page.getAttribute(el, 'data-fault'), 'worker');
    assert.match(await faultText(f.page), /^The figure table stopped: its background worker failed\.\n+Press Compute the table to try again\.\n+simulated crash/);
    assert.deepEqual(await disabled(f.page), { 'Compute the table': false, Stop: true, 'Quick (fewer batches)': false });
    // Every worker's crash has arrived by now (each 20 ms after its start): still one fault.
    await f.page.waitForTimeout(300);
    assert.equal(await f.page.evaluate(() => window.__faults), 1, 'four dead workers are reported once');
    assert.equal(await f.page.locator(el).locator('.fault:not([hidden])').count(), 1);
    await f.page.evaluate(() => (window.__breakWorkers = false));
    await clickButton(f.page, el, 'Compute the table');
    await waitState(f.page, el, ['running']);
    assert.equal(await faultText(f.page), '');
    assert.equal(await f.page.getAttribute(el, 'data-fault'), null);
    // The pool's 4 workers run; Stop ends every one of them.
    const deadline = Date.now() + 30000;
    while (f.page.workers().length < 4 && Date.now() < deadline) await f.page.waitForTimeout(50);
    assert.equal(f.page.workers().length, 4, 'the table runs on 4 workers');
    await f.page.waitForFunction((t) => document.querySelector(t).shadowRoot.querySelector('tr.pending'), el, { timeout: 30000 });
    await clickButton(f.page, el, 'Stop');
    await waitState(f.page, el, ['ready']);
    while (f.page.workers().length > 0 && Date.now() < deadline + 5000) await f.page.waitForTimeout(50);
    assert.equal(f.page.workers().length, 0, 'Stop ended every worker');
    // The figure that was under way says it will not come, and the stop is announced.
    assert.doesNotMatch(await shadowText(f.page, el, 'tbody'), /computing…/);
    assert.match(await shadowText(f.page, el, 'tr.pending'), /stopped before this figure was done/);
    assert.equal(await shadowText(f.page, el, '[aria-live]'), 'Figure table stopped.');
    assert.deepEqual(f.problems.filter((p) => !p.includes('stopped: its background worker failed')), []);
    await f.context.close();
  });
});
