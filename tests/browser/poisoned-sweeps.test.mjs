// The poisoned web's exercises 6 and 7 as the page offers them: the gate set exactly from
// its presets or its number field, the gate sweep (duplicates and wrong associations
// against γ over seeds, in a worker) and the clutter sweep (false landmarks with and
// without the provisional list against the clutter rate), read from the widget's data-*
// readouts; their charts at desktop width and at 390 px, with nothing wider than the
// widget.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import { slam, runs } from '../node/load.mjs';
import { breakableWorkers, clickButton, launch, num, outDir, settled, shadowText, startServer, waitState, watchedPage } from './harness.mjs';

const el = 'ekf-poisoned-web';
/** The detail of the poisoned web's next `ekf-run-done` for `run` (listened for on the
 * element), and whether the element's result property holds that same result. */
const doneEvent = (page, run) =>
  page.evaluate(
    (r) =>
      new Promise((resolve) => {
        const e = document.querySelector('ekf-poisoned-web');
        const on = (ev) => {
          if (ev.detail.run !== r) return;
          e.removeEventListener('ekf-run-done', on);
          resolve({ result: ev.detail.result, pool: ev.detail.pool, sameAsProperty: e[`${r}Result`] === ev.detail.result });
        };
        e.addEventListener('ekf-run-done', on);
      }),
    run,
  );

let server;
let browser;
let w;

before(async () => {
  server = await startServer();
  browser = await launch();
  w = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
  await w.page.goto(server.url);
  await waitState(w.page, el, ['ready']);
});

after(async () => {
  await browser?.close();
  await server?.close();
});

const untilData = (name, want, timeout = 30000) =>
  w.page.waitForFunction(([s, n, v]) => document.querySelector(s).getAttribute(n) === v, [el, name, String(want)], {
    timeout,
    polling: 50,
  });

/** A sweep's JSON readout as [x, value] pairs sorted by x. */
const sorted = (json) =>
  Object.entries(JSON.parse(json))
    .map(([k, v]) => [Number(k), v])
    .sort((a, b) => a[0] - b[0]);

/** The widget's sections that must fit its width: nothing inside scrolls sideways. */
async function overflowing(page) {
  return page.locator(el).evaluate((host) => {
    const box = host.getBoundingClientRect();
    const out = [];
    for (const e of host.shadowRoot.querySelectorAll('.sweep, .sweep canvas, .sweep .legend, .sweep p, .controls')) {
      const r = e.getBoundingClientRect();
      if (r.width && (r.left < box.left - 0.5 || r.right > box.right + 0.5)) out.push(`${e.localName}.${e.className} ${r.left}…${r.right}`);
      if (e.scrollWidth > e.clientWidth + 1 && e.localName !== 'canvas') out.push(`${e.localName}.${e.className} scrolls`);
    }
    return out;
  });
}

async function shots(name) {
  writeFileSync(`${outDir}/${name}-desktop.png`, await w.page.locator(el).locator('section.sweep', { hasText: name === 'gate-sweep' ? 'Exercise 6' : 'Exercise 7' }).screenshot());
}

describe('the poisoned web, exercises 6 and 7', () => {
  test('the gate: a preset or a typed value sets γ exactly and replays to the current step; a value out of range is refused in place', async () => {
    await clickButton(w.page, el, '+100 steps');
    await settled(w.page, el);
    // The event log numbers beacons from 1, as the loop lab does: the package's events
    // for the same world, its 0-based beacon index plus 1, line for line.
    const lab = new slam.PoisonedWeb({ seed: 1, straightLengthM: 14, clutterRate: 0.5, gate: 9.21, provisional: true });
    const beacons = lab.world().beacons.length;
    const events = lab.step(100).events;
    lab.free();
    assert.deepEqual(
      [await num(w.page, el, 'data-seed'), await num(w.page, el, 'data-straight-length-m'), await num(w.page, el, 'data-clutter'), await num(w.page, el, 'data-gate'), await w.page.getAttribute(el, 'data-provisional')],
      [1, 14, 0.5, 9.21, 'true'],
      'the widget runs the world the test replays',
    );
    const logged = (await shadowText(w.page, el, 'pre.log')).split('\n').flatMap((l) => l.match(/← beacon (\d+)$/)?.slice(1) ?? []).map(Number).reverse();
    const want = events.filter((e) => e.beacon !== undefined).map((e) => e.beacon + 1);
    assert.ok(want.includes(1), 'the first beacon is seen in the first 100 steps');
    assert.deepEqual(logged, want.slice(-logged.length));
    assert.ok(logged.length > 0 && logged.every((b) => b >= 1 && b <= beacons), logged.join(','));
    const liveText = () => w.page.locator(el).evaluate((host) => host.shadowRoot.querySelector('[aria-live]').textContent);
    const heardBefore = await liveText();
    await clickButton(w.page, el, '5.99');
    await untilData('data-gate', 5.99);
    await settled(w.page, el);
    assert.equal(await num(w.page, el, 'data-step'), 100, 'replayed to the current step');
    // The live region says the replayed state: the new gate and its counts.
    const counts = async (a) =>
      `${await num(w.page, el, `data-${a}-landmarks`)} live landmarks, ${await num(w.page, el, `data-${a}-duplicates`)} duplicates, ` +
      `${await num(w.page, el, `data-${a}-false-landmarks`)} false landmarks, ${await unmapped(a)}, ` +
      `${await num(w.page, el, `data-${a}-wrong-associations`)} wrong associations so far`;
    const unmapped = async (a) => {
      const n = await num(w.page, el, `data-${a}-unmapped-beacons`);
      return `${n} beacon${n === 1 ? '' : 's'} unmapped`;
    };
    let heard = await liveText();
    assert.notEqual(heard, heardBefore);
    assert.ok(heard.startsWith('Replayed to step 100. γ = 5.99, clutter 0.5 per step, provisional list on. '), heard);
    assert.ok(heard.includes(`individual ML: ${await counts('individual')}`), heard);
    assert.ok(heard.includes(`JCBB: ${await counts('jcbb')}.`), heard);
    assert.match(await shadowText(w.page, el, '.readouts'), /γ_gate \/ χ²_new 5\.99 \//);
    assert.match(await shadowText(w.page, el, '.gate'), /P = 95\.0%/);
    assert.equal(await w.page.locator(el).getByRole('button', { name: '5.99', exact: true }).getAttribute('aria-pressed'), 'true');
    const field = w.page.locator(el).getByLabel('Gate γ');
    assert.equal(await field.inputValue(), '5.99');
    await field.fill('7.25');
    await field.press('Enter');
    await untilData('data-gate', 7.25);
    await settled(w.page, el);
    heard = await liveText();
    assert.ok(heard.startsWith('Replayed to step 100. γ = 7.25, '), heard);
    assert.ok(heard.includes(`individual ML: ${await counts('individual')}`), heard);
    assert.equal(await w.page.locator(el).getByRole('button', { name: '5.99', exact: true }).getAttribute('aria-pressed'), 'false');
    await field.fill('30');
    await field.press('Enter');
    assert.equal(await field.getAttribute('aria-invalid'), 'true');
    assert.match(await shadowText(w.page, el, '.gate'), /γ takes 1 … 25/);
    assert.equal(await num(w.page, el, 'data-gate'), 7.25, 'the lab keeps the last gate it took');
    await clickButton(w.page, el, '9.21');
    await untilData('data-gate', 9.21);
    assert.equal(await field.getAttribute('aria-invalid'), null);
    await clickButton(w.page, el, 'Reset');
    await settled(w.page, el);
  });

  test('exercise 6 by hand: clutter 0, γ = 3, three laps — the map keeps the drifting estimate and every landmark in view', async () => {
    const clutter = w.page.locator(el).getByRole('slider', { name: 'Clutter' });
    await clutter.fill('0');
    await untilData('data-clutter', 0);
    await clickButton(w.page, el, '3');
    await untilData('data-gate', 3);
    await settled(w.page, el);
    const end = await num(w.page, el, 'data-max-steps');
    while ((await num(w.page, el, 'data-step')) < end) {
      await clickButton(w.page, el, '+100 steps');
      await settled(w.page, el);
    }
    assert.equal(await num(w.page, el, 'data-step'), end);
    // Without clutter every landmark comes from a beacon, so more landmarks than beacons is
    // the poisoning: a gate too small births a beacon again, and each extra copy counts as
    // a duplicate; nothing is false.
    const beacons = new slam.LoopLab().world().beacons.length;
    const landmarks = await num(w.page, el, 'data-landmarks');
    assert.ok(landmarks > beacons, `seed 1 at γ = 3 keeps ${landmarks} landmarks for ${beacons} beacons: the map is poisoned here`);
    assert.equal(await num(w.page, el, 'data-false-landmarks'), 0);
    // Every landmark beyond one per mapped beacon is a duplicate.
    const duplicates = await num(w.page, el, 'data-duplicates');
    const unmapped = await num(w.page, el, 'data-unmapped-beacons');
    assert.equal(landmarks, beacons - unmapped + duplicates, `${landmarks} landmarks, ${duplicates} duplicates, ${unmapped} beacons unmapped`);
    const png = await w.page.locator(el).locator('canvas.view').screenshot();
    writeFileSync(`${outDir}/poisoned-web-gate3.png`, png);
    const { PNG } = await import('pngjs');
    const img = PNG.sync.read(png);
    // Anything drawn (trail, ellipses, rays) differs from the canvas's #fbfbfd by far more
    // than the faint lap band does; none of it may reach the 4 px inside the border.
    const drawn = (x, y) => {
      const i = 4 * (y * img.width + x);
      return Math.abs(img.data[i] - 251) > 24 || Math.abs(img.data[i + 1] - 251) > 24 || Math.abs(img.data[i + 2] - 253) > 24;
    };
    let inside = 0;
    let edge = 0;
    for (let y = 2; y < img.height - 2; y++)
      for (let x = 2; x < img.width - 2; x++) {
        if (!drawn(x, y)) continue;
        inside++;
        if (y < 6 || y >= img.height - 6 || x < 6 || x >= img.width - 6) edge++;
      }
    assert.ok(inside > 500, `${inside} pixels drawn`);
    assert.equal(edge, 0, `${edge} drawn pixels at the map's edge`);
    await clutter.fill('0.5');
    await untilData('data-clutter', 0.5);
    await clickButton(w.page, el, '9.21');
    await untilData('data-gate', 9.21);
    await clickButton(w.page, el, 'Reset');
    await settled(w.page, el);
  });

  test('gate sweep: duplicates highest at the smallest gate, wrong associations highest at the largest (≥ 10 seeds)', async () => {
    const heard = doneEvent(w.page, 'gateSweep');
    await clickButton(w.page, el, 'Sweep gates');
    await untilData('data-gate-sweep-state', 'running');
    await untilData('data-gate-sweep-state', 'done', 180000);
    // Its ekf-run-done event carried the result the widget draws, and its property holds it.
    const event = await heard;
    assert.equal(event.sameAsProperty, true);
    const means = (r) =>
      JSON.stringify(Object.fromEntries(r.points.map((p) => [p.gate, { duplicates: p.duplicates.mean, unmapped: p.unmappedBeacons.mean, wrong: p.wrong.mean }])));
    assert.equal(means(event.result[0]), await w.page.getAttribute(el, 'data-gate-sweep'));
    assert.equal(means(event.result[1]), await w.page.getAttribute(el, 'data-gate-sweep-jcbb'));
    const seeds = await num(w.page, el, 'data-gate-sweep-seeds');
    assert.ok(seeds >= 10, `${seeds} seeds`);
    const pts = sorted(await w.page.getAttribute(el, 'data-gate-sweep'));
    assert.ok(pts.length >= 4, `${pts.length} gates`);
    for (const g of [3, 5.99, 9.21, 20]) assert.ok(pts.some(([x]) => x === g), `the sweep has γ = ${g}`);
    const argmax = (key) => pts.reduce((a, b) => (b[1][key] > a[1][key] ? b : a))[0];
    const dup = pts.map(([g, v]) => `${g}: ${v.duplicates}`).join(', ');
    const wrong = pts.map(([g, v]) => `${g}: ${v.wrong}`).join(', ');
    console.log(`gate sweep, ${seeds} seeds, in ${await w.page.getAttribute(el, 'data-gate-sweep-seconds')} s\n  duplicates ${dup}\n  wrong ${wrong}`);
    assert.equal(argmax('duplicates'), pts[0][0], `duplicates: ${dup}`);
    assert.equal(argmax('wrong'), pts[pts.length - 1][0], `wrong associations: ${wrong}`);
    // JCBB on the same seeds and gates: the right arm of the U flattens.
    const jcbb = sorted(await w.page.getAttribute(el, 'data-gate-sweep-jcbb'));
    assert.deepEqual(jcbb.map(([g]) => g), pts.map(([g]) => g));
    const [last, jLast] = [pts[pts.length - 1], jcbb[jcbb.length - 1]];
    console.log(`  JCBB: duplicates ${jcbb.map(([g, v]) => `${g}: ${v.duplicates}`).join(', ')}\n  JCBB: wrong ${jcbb.map(([g, v]) => `${g}: ${v.wrong}`).join(', ')}`);
    assert.ok(jLast[1].wrong < last[1].wrong, `γ = ${last[0]}: JCBB ${jLast[1].wrong} wrong associations, individual ML ${last[1].wrong}`);
    // The chart's legend and the reading in words.
    const text = await shadowText(w.page, el, 'section.sweep');
    for (const key of ['duplicates, individual ML (left axis)', 'beacons unmapped, individual ML (left axis)', 'wrong associations, individual ML (right axis)', 'duplicates, JCBB', 'wrong associations, JCBB'])
      assert.ok(text.includes(key), `legend: ${key}`);
    // The two arms told apart, in the package's numbers: at the largest gate the map is
    // as large as the world, its duplicates matched by unmapped beacons (swaps).
    const r = event.result[0];
    const hi = r.points[r.points.length - 1];
    console.log(`  γ = ${hi.gate}: ${hi.landmarks.mean} landmarks for ${r.beacons} beacons, ${hi.duplicates.mean} duplicates, ${hi.unmappedBeacons.mean} unmapped`);
    assert.ok(hi.unmappedBeacons.mean >= 0.8 * hi.duplicates.mean && hi.duplicates.mean > 0, 'the right arm’s duplicates are swaps');
    const said = `At γ = ${hi.gate}: ${hi.landmarks.mean.toFixed(2)} landmarks for ${r.beacons} beacons, ${hi.duplicates.mean.toFixed(2)} duplicates, ${hi.unmappedBeacons.mean.toFixed(2)} beacons unmapped`;
    assert.ok(text.includes(said), `the reading says: ${said}`);
    // The gate from which on the two left-axis curves coincide, by the sweep's own means.
    let from = null;
    for (let i = r.points.length - 1; i >= 0 && r.points[i].duplicates.mean > 0 && r.points[i].unmappedBeacons.mean === r.points[i].duplicates.mean; i--) from = r.points[i].gate;
    if (from !== null) assert.match(text, new RegExp(`From γ = ${from} up the two left-axis curves coincide`));
    assert.match(text, new RegExp(`Landmarks beyond the ${r.beacons} beacons, where the left arm fades: ${(r.points[0].landmarks.mean - r.beacons).toFixed(2)} at γ = ${r.points[0].gate}, `));
    assert.match(text, new RegExp(`duplicates are most at γ = ${pts[0][0]} `));
    assert.match(text, new RegExp(`most at γ = ${last[0]} `));
    assert.match(text, new RegExp(`JCBB, same seeds: ${jLast[1].wrong.toFixed(1)} wrong associations at γ = ${last[0]}`));
    // The chart draws: the canvas holds both curves' colours.
    const png = await w.page.locator(el).locator('section.sweep canvas').first().screenshot();
    writeFileSync(`${outDir}/gate-sweep-chart.png`, png);
    await shots('gate-sweep');
    assert.deepEqual(await overflowing(w.page), []);
  });

  test('clutter sweep: with the list below without at every clutter > 0; where the list stops helping is marked and reported', async () => {
    const heard = doneEvent(w.page, 'clutterSweep');
    await clickButton(w.page, el, 'Sweep clutter');
    await untilData('data-clutter-sweep-state', 'running');
    await untilData('data-clutter-sweep-state', 'done', 600000);
    const event = await heard;
    assert.equal(event.sameAsProperty, true);
    assert.equal(
      JSON.stringify(Object.fromEntries(event.result.points.map((p) => [p.clutterRate, { with: p.with.mean, without: p.without.mean }]))),
      await w.page.getAttribute(el, 'data-clutter-sweep'),
    );
    assert.equal(String(event.result.listStopsHelpingAt ?? 'none'), await w.page.getAttribute(el, 'data-list-stops-helping-at'));
    const seeds = await num(w.page, el, 'data-clutter-sweep-seeds');
    assert.ok(seeds >= 10, `${seeds} seeds`);
    const pts = sorted(await w.page.getAttribute(el, 'data-clutter-sweep'));
    console.log(
      `clutter sweep, ${seeds} seeds, ${await w.page.getAttribute(el, 'data-clutter-sweep-steps')} steps, in ${await w.page.getAttribute(el, 'data-clutter-sweep-seconds')} s\n  ` +
        pts.map(([c, v]) => `${c}: ${v.with} / ${v.without}`).join(', '),
    );
    assert.ok(pts.filter(([c]) => c > 0).length >= 5);
    for (const [c, v] of pts) if (c > 0) assert.ok(v.with < v.without, `clutter ${c}: with ${v.with}, without ${v.without}`);
    assert.equal(await w.page.getAttribute(el, 'data-with-below-without'), 'true');
    // The rule the package states: the first rate above 0 where the filter without the
    // list keeps fewer than helpsFactor (twice) as many; the sweep ends there.
    const empty = new runs.ClutterSweep();
    const factor = empty.result().helpsFactor;
    empty.free();
    assert.equal(factor, 2);
    const stop = pts.find(([c, v]) => c > 0 && v.without < factor * v.with);
    const at = await w.page.getAttribute(el, 'data-list-stops-helping-at');
    assert.ok(stop, 'the list stops helping within the sweep');
    assert.equal(Number(at), stop[0]);
    assert.equal(pts[pts.length - 1][0], stop[0], 'the sweep ends at the rate where the list stops helping');
    // The cells run: every rate's up to the stop (with and without the list, every seed);
    // past it, only a worker with nothing else to do ran cells of the next rate, and none
    // further ahead.
    const needed = pts.length * 2 * seeds;
    assert.ok(event.pool.cells >= needed && event.pool.cells <= needed + 2 * seeds, `${event.pool.cells} cells run for ${needed} needed, on ${event.pool.workers} workers`);
    const text = await shadowText(w.page, el, 'section.sweep:last-of-type');
    assert.match(text, new RegExp(`it stops at ${stop[0]} false detections per frame`));
    // The ratio there reads as below the rule, never rounded onto it.
    const ratio = text.match(/with, ([0-9.]+)×\./);
    assert.ok(ratio && Number(ratio[1]) < factor, `the stop's ratio prints ${ratio?.[1]}, below ${factor}`);
    // What changes there, in the filter's own terms: with the list on every landmark is
    // born by promotion, with the package's promotion settings; the false landmarks it
    // leaves grow with the rate, from the sweep's own numbers.
    const lab = new slam.PoisonedWeb();
    const filter = lab.filterCopy();
    const { promoteAfter, candidateWindow } = filter.config();
    filter.free();
    lab.free();
    const summary = await shadowText(w.page, el, 'section.sweep:last-of-type .summary');
    assert.ok(summary.includes(`By the sweep’s rule for “helping” it stops at ${stop[0]} false detections per frame, the first rate at which the filter without it keeps fewer than ${factor}× as many`), summary);
    assert.ok(summary.includes(`a candidate becomes a landmark only with ${promoteAfter} consistent sightings`), summary);
    assert.ok(summary.includes(`within ${candidateWindow} frames of its first`), summary);
    assert.ok(summary.includes(`fall near one another ${promoteAfter} times in ${candidateWindow} frames`), summary);
    const [firstRate, first] = pts.find(([c]) => c > 0);
    assert.ok(stop[1].with > first.with, `false landmarks with the list: ${first.with} at ${firstRate}, ${stop[1].with} at ${stop[0]}`);
    assert.ok(summary.includes(`grows with the clutter rate: ${first.with.toFixed(1)} at ${firstRate} per frame, ${stop[1].with.toFixed(1)} at ${stop[0]}.`), summary);
    assert.ok(summary.includes(`it has stopped earning its delay: every real beacon, too, waits for ${promoteAfter} sightings`), summary);
    await shots('clutter-sweep');
    assert.deepEqual(await overflowing(w.page), []);
  });

  test('at 390 px the sweeps\u2019 charts, legends and readings fit the widget', async () => {
    await w.page.setViewportSize({ width: 390, height: 844 });
    await w.page.waitForTimeout(300);
    const page = await w.page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    assert.ok(page <= 0, `the page is ${page} px wider than the viewport`);
    assert.deepEqual(await overflowing(w.page), []);
    // The charts followed the width.
    const widths = await w.page.locator(el).evaluate((host) =>
      [...host.shadowRoot.querySelectorAll('.sweep .chart')].map((c) => [c.getBoundingClientRect().width, c.querySelector('canvas').getBoundingClientRect().width]),
    );
    for (const [box, canvas] of widths) assert.ok(canvas <= box + 1, `a chart's canvas is ${canvas} px in a ${box} px box`);
    for (const [name, text] of [['gate-sweep', 'Exercise 6'], ['clutter-sweep', 'Exercise 7']])
      writeFileSync(`${outDir}/${name}-390.png`, await w.page.locator(el).locator('section.sweep', { hasText: text }).screenshot());
    await w.page.setViewportSize({ width: 1280, height: 900 });
  });

  test('no console error on the way', () => assert.deepEqual(w.problems, []));
});

describe('a sweep whose worker dies', () => {
  test('says so in its own section, leaves the lab working, and its button retries', async () => {
    const b = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await b.context.addInitScript(breakableWorkers);
    await b.page.goto(server.url);
    await waitState(b.page, el, ['ready']);
    const state = () => b.page.getAttribute(el, 'data-gate-sweep-state');
    await clickButton(b.page, el, 'Sweep gates');
    await b.page.waitForFunction((s) => document.querySelector(s).getAttribute('data-gate-sweep-state') === 'error', el);
    const text = await b.page.locator(el).evaluate((host) => host.shadowRoot.querySelector('.sweep-error:not([hidden])')?.innerText);
    assert.match(text ?? '', /^The gate sweep stopped: its background worker failed\. Press Sweep gates to try again\.\s*simulated crash/);
    assert.equal(await b.page.getAttribute(el, 'data-state'), 'ready', 'the lab shows no fault');
    assert.equal(await b.page.getAttribute(el, 'data-fault'), null);
    await clickButton(b.page, el, '+100 steps');
    await settled(b.page, el);
    assert.equal(await num(b.page, el, 'data-step'), 100, 'the lab still steps');
    await b.page.evaluate(() => (window.__breakWorkers = false));
    await clickButton(b.page, el, 'Sweep gates');
    await b.page.waitForFunction((s) => document.querySelector(s).getAttribute('data-gate-sweep-state') === 'done', el, { timeout: 180000 });
    assert.equal(await state(), 'done');
    assert.equal(await b.page.locator(el).locator('.sweep-error:not([hidden])').count(), 0, 'the message went with the retry');
    assert.deepEqual(b.problems.filter((p) => !p.includes('stopped: its background worker failed')), []);
    await b.context.close();
  });
});
