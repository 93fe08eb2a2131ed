// The widgets' attributes behave like the package's API: every documented attribute
// (web/src/attributes.ts, the definitions the README's table is generated from) is
// observed — changed after load, the widget does what its row says, read back from the
// widget's readouts — and an invalid value is refused with a visible warning and a
// console.warn naming the attribute and what it accepts, and the default is used instead.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { defs } from '../../scripts/attribute-defs.mjs';
import { chapterSession, clickButton, num, settled, shadowText, waitRun, waitState, watchedPage } from './harness.mjs';
import { slam } from '../node/load.mjs';

const { ELEMENTS, accepted, kebab, observedNames } = defs;

let w; // reduced motion: nothing starts by itself unless a test asks
let warnings; // console.warn messages of `w`
const chapter = chapterSession(async () => {
  w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
  warnings = [];
  w.page.on('console', (m) => m.type() === 'warning' && warnings.push(m.text()));
  await w.page.goto(chapter.url);
  for (const el of ELEMENTS) await waitState(w.page, el.tag, ['ready', 'deferred']);
  await w.page.locator('ekf-real-data').scrollIntoViewIfNeeded();
  await waitState(w.page, 'ekf-real-data', ['ready']);
});

const set = (page, tag, name, value) =>
  page.evaluate(([t, n, v]) => (v === null ? document.querySelector(t).removeAttribute(n) : document.querySelector(t).setAttribute(n, v)), [
    tag,
    name,
    value,
  ]);
const attr = (page, tag, name) => page.getAttribute(tag, name);
const until = (page, tag, name, want, timeout = 30000) =>
  page
    .waitForFunction(([t, n, v]) => document.querySelector(t).getAttribute(n) === v, [tag, name, String(want)], { timeout, polling: 20 })
    .catch(async () => assert.fail(`${tag} ${name} stayed ${await attr(page, tag, name)}, not ${want}`));

/** Workers gone: every one the page started has ended. */
async function noWorkers(p) {
  const deadline = Date.now() + 10000;
  while (p.workers().length > 0 && Date.now() < deadline) await p.waitForTimeout(50);
  assert.equal(p.workers().length, 0, 'every worker ended');
}

/** The `workers` cap: run `run` (its state attribute `data-<state>-state`) started by
 * `button` with `workers` at 1 starts one worker, and at 2 as many as the reader's cores
 * allow (`navigator.hardwareConcurrency`, at most 2); a run still under way is ended by
 * `stop(p)`, one done says how many it used; either way every worker ends. */
const workersCap = (tag, button, state, stop) => async (p) => {
  const cores = await p.evaluate(() => navigator.hardwareConcurrency || 1);
  for (const [cap, want] of [
    ['1', 1],
    ['2', Math.min(2, cores)],
  ]) {
    await set(p, tag, 'workers', cap);
    assert.equal(await p.$eval(tag, (e) => e.workers), Number(cap), 'the property reads the attribute');
    let started = 0;
    const count = () => started++;
    p.on('worker', count);
    await clickButton(p, tag, button);
    const deadline = Date.now() + 30000;
    while (started < want && Date.now() < deadline) await p.waitForTimeout(50);
    // A pool starts all of its workers at once: none comes later.
    await p.waitForTimeout(500);
    p.off('worker', count);
    assert.equal(started, want, `${tag} workers=${cap}: workers started`);
    if ((await attr(p, tag, `data-${state}-state`)) === 'done') assert.equal(await num(p, tag, `data-${state}-workers`), want);
    else await stop(p);
    await noWorkers(p);
  }
  await set(p, tag, 'workers', null);
};

/** Ends an element's runs by taking it off the page and putting it back. */
const bounce = (tag) => (p) =>
  p.evaluate((t) => {
    const e = document.querySelector(t);
    const [parent, next] = [e.parentNode, e.nextSibling];
    e.remove();
    parent.insertBefore(e, next);
  }, tag);

/**
 * One case per documented attribute: `run(page)` changes it on the loaded page and
 * asserts the effect, then puts it back. `motion`: run in a page where motion is allowed
 * (autoplay, autorun).
 */
const EFFECTS = {
  'ekf-loop-lab': {
    seed: async (p) => {
      const t = 'ekf-loop-lab';
      const rmseAt100 = async () => {
        await clickButton(p, t, '+100 steps');
        await settled(p, t);
        assert.equal(await num(p, t, 'data-step'), 100);
        return num(p, t, 'data-map-rmse');
      };
      const one = await rmseAt100();
      await set(p, t, 'seed', '7');
      await until(p, t, 'data-seed', 7);
      assert.equal(await num(p, t, 'data-step'), 0, 'another seed is another world: the lab restarts');
      // At step 0 there is no map yet: its readouts are empty, not zero.
      assert.match(await shadowText(p, t, '.readouts'), /claimed map σ —\s+actual map RMSE —\s+RMSE \/ claimed —/);
      assert.equal(await p.locator(t).getByLabel('Seed', { exact: true }).inputValue(), '7');
      const seven = await rmseAt100();
      assert.notEqual(seven, one, 'another seed, other noise');
      // Without the attribute, the seed is the package's default.
      await set(p, t, 'seed', null);
      await until(p, t, 'data-seed', slam.defaultLoopSeed());
      assert.equal(await p.locator(t).getByLabel('Seed', { exact: true }).inputValue(), String(slam.defaultLoopSeed()));
    },
    'straight-length-m': async (p) => {
      const t = 'ekf-loop-lab';
      await set(p, t, 'straight-length-m', '20');
      await until(p, t, 'data-straight-length-m', 20);
      const long = await num(p, t, 'data-max-steps');
      // The alias, when the canonical name is absent.
      await set(p, t, 'straight-length-m', null);
      await set(p, t, 'loop-length', '8');
      await until(p, t, 'data-straight-length-m', 8);
      assert.ok((await num(p, t, 'data-max-steps')) < long, 'a shorter lap has fewer steps');
      await set(p, t, 'loop-length', null);
      await until(p, t, 'data-straight-length-m', 14);
    },
    laps: async (p) => {
      const t = 'ekf-loop-lab';
      const two = await num(p, t, 'data-max-steps');
      await set(p, t, 'laps', '1');
      await until(p, t, 'data-max-steps', Math.round(two / 2));
      // Stepping past the run's end is refused: the button is disabled once the lap is done.
      const more = p.locator(t).getByRole('button', { name: '+100 steps', exact: true });
      for (let i = 0; i < 7 && (await more.isEnabled()); i++) {
        await more.click();
        await settled(p, t);
      }
      assert.equal(await num(p, t, 'data-step'), Math.round(two / 2), 'the run stops after one lap');
      assert.ok(await more.isDisabled(), 'at the run’s end there is nothing more to step');
      await set(p, t, 'laps', null);
      await until(p, t, 'data-max-steps', two);
      await clickButton(p, t, 'Reset');
      await settled(p, t);
    },
    speed: async (p) => {
      const t = 'ekf-loop-lab';
      await set(p, t, 'speed', '50');
      await until(p, t, 'data-speed', 50);
      assert.equal(await p.locator(t).getByLabel('Speed').getAttribute('aria-valuetext'), '50×');
      await set(p, t, 'speed', null);
      await until(p, t, 'data-speed', 10);
    },
    'diagonal-only': async (p) => {
      const t = 'ekf-loop-lab';
      await clickButton(p, t, '+100 steps');
      await settled(p, t);
      const honest = await num(p, t, 'data-claimed-sigma');
      await set(p, t, 'diagonal-only', '');
      await until(p, t, 'data-diagonal-only', true);
      await settled(p, t);
      assert.equal(await num(p, t, 'data-step'), 100, 'the same world, replayed to the same step');
      assert.ok(await p.locator(t).getByLabel('Diagonal only', { exact: false }).isChecked());
      assert.ok((await num(p, t, 'data-claimed-sigma')) < honest, 'the ablation claims a smaller σ');
      await set(p, t, 'diagonal-only', null);
      await until(p, t, 'data-diagonal-only', false);
      await settled(p, t);
    },
    autoplay: { motion: true, run: (p) => autoplay(p, 'ekf-loop-lab') },
    workers: async (p) => {
      const t = 'ekf-loop-lab';
      const button = await p.locator(t).getByRole('button', { name: /^Pool \d+ seeds$/ }).innerText();
      await workersCap(t, button, 'pool', bounce(t))(p);
      await waitState(p, t, ['ready']);
    },
  },
  'ekf-nees-chart': {
    'straight-length-m': async (p) => {
      const t = 'ekf-nees-chart';
      // Before any Monte Carlo: the slider moves, nothing runs.
      await set(p, t, 'straight-length-m', '8');
      await until(p, t, 'data-straight-length-m', 8);
      assert.equal(await p.locator(t).locator('input[type=range]').inputValue(), '8');
      assert.equal(await attr(p, t, 'data-state'), 'ready');
      // After one: it is redone at the new length.
      await set(p, t, 'runs', '4');
      await clickButton(p, t, 'Run Monte Carlo');
      await waitRun(p, t, 'monte-carlo', ['done'], 60000);
      assert.equal(await num(p, t, 'data-loop-length'), 8);
      await set(p, t, 'straight-length-m', '6');
      await until(p, t, 'data-loop-length', 6, 60000);
      await waitRun(p, t, 'monte-carlo', ['done'], 60000);
      await set(p, t, 'straight-length-m', null);
      await until(p, t, 'data-loop-length', 14, 60000);
      await waitRun(p, t, 'monte-carlo', ['done'], 60000);
    },
    runs: async (p) => {
      const t = 'ekf-nees-chart';
      // The previous case left a 4-run Monte Carlo drawn.
      await set(p, t, 'runs', '6');
      await until(p, t, 'data-runs', 6, 60000);
      await waitRun(p, t, 'monte-carlo', ['done'], 60000);
      assert.match(await shadowText(p, t, '.legend'), /6-run 95% band/);
      assert.match(await shadowText(p, t, 'p.note:last-of-type'), /mean over 6 runs/);
      assert.equal(await p.locator(t).getByLabel('Runs M', { exact: true }).inputValue(), '6');
      await set(p, t, 'runs', '4');
      await until(p, t, 'data-runs', 4, 60000);
      await waitRun(p, t, 'monte-carlo', ['done'], 60000);
    },
    seed: async (p) => {
      const t = 'ekf-nees-chart';
      const one = await num(p, t, 'data-mean-nees');
      await set(p, t, 'seed', '5');
      await until(p, t, 'data-seed', 5, 60000);
      await waitRun(p, t, 'monte-carlo', ['done'], 60000);
      assert.notEqual(await num(p, t, 'data-mean-nees'), one, 'other seeds, other runs');
      assert.equal(await p.locator(t).getByLabel('Seed', { exact: true }).inputValue(), '5');
      await set(p, t, 'seed', null);
      await until(p, t, 'data-seed', 1, 60000);
      await waitRun(p, t, 'monte-carlo', ['done'], 60000);
    },
    mode: async (p) => {
      const t = 'ekf-nees-chart';
      await set(p, t, 'mode', 'single');
      await until(p, t, 'data-mode', 'single');
      assert.equal(await p.locator(t).getByLabel('Show').inputValue(), 'single');
      assert.equal(await num(p, t, 'data-curves'), 1);
      await set(p, t, 'mode', null);
      await until(p, t, 'data-mode', 'mean');
    },
    compare: async (p) => {
      const t = 'ekf-nees-chart';
      await set(p, t, 'compare', '');
      await until(p, t, 'data-variants', 'standard,firstEstimates,rightInvariant', 60000);
      assert.equal(await num(p, t, 'data-curves'), 3);
      assert.ok(await p.locator(t).getByLabel('Compare linearizations').isChecked());
      await set(p, t, 'compare', null);
      await until(p, t, 'data-variants', 'standard', 60000);
      await waitRun(p, t, 'monte-carlo', ['done'], 60000);
    },
    autorun: {
      motion: true,
      run: async (p) => {
        const t = 'ekf-nees-chart';
        await set(p, t, 'runs', '4');
        assert.equal(await attr(p, t, 'data-state'), 'ready');
        await set(p, t, 'autorun', '');
        await waitRun(p, t, 'monte-carlo', ['done'], 60000);
        assert.equal(await num(p, t, 'data-runs'), 4);
      },
    },
    workers: async (p) => {
      const t = 'ekf-nees-chart';
      const cores = await p.evaluate(() => navigator.hardwareConcurrency || 1);
      // The earlier cases left a 4-run Monte Carlo drawn; the cap applies to the next run.
      for (const [cap, want] of [
        ['1', 1],
        ['2', Math.min(2, cores)],
      ]) {
        await set(p, t, 'workers', cap);
        await clickButton(p, t, 'Run Monte Carlo');
        await waitRun(p, t, 'monte-carlo', ['running'], 5000).catch(() => {});
        await waitRun(p, t, 'monte-carlo', ['done'], 60000);
        assert.equal(await num(p, t, 'data-monte-carlo-workers'), want, `workers=${cap}`);
        assert.match(await shadowText(p, t, '.controls'), new RegExp(`on ${want} workers?\\b`));
      }
      await set(p, t, 'workers', null);
      await noWorkers(p);
    },
  },
  'ekf-scaling-meter': {
    'max-ms': async (p) => {
      const t = 'ekf-scaling-meter';
      await set(p, t, 'max-ms', '1');
      await until(p, t, 'data-max-ms', 1);
      assert.match(await shadowText(p, t, 'p.note'), /one update takes 1 ms/);
      await clickButton(p, t, 'Measure');
      await waitRun(p, t, 'measurement', ['done'], 120000);
      const series = JSON.parse(await attr(p, t, 'data-series'));
      assert.match(await attr(p, t, 'data-stop-reason'), /^one update took \d+ ms at N = \d+$/);
      assert.ok(series.at(-1)[1] >= 1 && series.slice(0, -1).every(([, ms]) => ms < 1), JSON.stringify(series));
      await set(p, t, 'max-ms', '8');
    },
    'max-mb': async (p) => {
      const t = 'ekf-scaling-meter';
      await set(p, t, 'max-mb', '1');
      assert.match(await shadowText(p, t, 'p.note'), /would pass\s+1 MB/);
      await clickButton(p, t, 'Measure');
      await waitRun(p, t, 'measurement', ['done'], 60000);
      assert.match(await attr(p, t, 'data-stop-reason'), /^a dense Σ at N = \d+ would pass 1 MB$/);
      await set(p, t, 'max-mb', null);
    },
    'max-n': async (p) => {
      const t = 'ekf-scaling-meter';
      await set(p, t, 'max-n', '30');
      await until(p, t, 'data-max-n', 30);
      await clickButton(p, t, 'Measure');
      await waitRun(p, t, 'measurement', ['done'], 60000);
      assert.equal(await attr(p, t, 'data-stop-reason'), 'reached the largest N, 30');
      assert.deepEqual(JSON.parse(await attr(p, t, 'data-series')).map(([n]) => n), [10, 14, 20, 30]);
    },
    seed: async (p) => {
      const t = 'ekf-scaling-meter';
      // max-n is still 30 from the case before: a short measurement.
      await set(p, t, 'seed', '9');
      await clickButton(p, t, 'Measure');
      await waitRun(p, t, 'measurement', ['done'], 60000);
      assert.equal(await num(p, t, 'data-seed'), 9);
      // A change while measuring restarts the measurement with it.
      await set(p, t, 'max-n', '100000');
      await set(p, t, 'max-ms', '20');
      await clickButton(p, t, 'Measure');
      await set(p, t, 'seed', '3');
      await until(p, t, 'data-seed', 3);
      await set(p, t, 'max-n', '30');
      await waitRun(p, t, 'measurement', ['done'], 60000);
      assert.equal(await attr(p, t, 'data-stop-reason'), 'reached the largest N, 30');
      for (const a of ['seed', 'max-n', 'max-ms']) await set(p, t, a, null);
    },
    autorun: {
      motion: true,
      run: async (p) => {
        const t = 'ekf-scaling-meter';
        await set(p, t, 'max-n', '20');
        await set(p, t, 'autorun', '');
        await waitRun(p, t, 'measurement', ['done'], 60000);
        assert.equal(await num(p, t, 'data-points'), 3);
      },
    },
  },
  'ekf-poisoned-web': {
    seed: async (p) => {
      const t = 'ekf-poisoned-web';
      await clickButton(p, t, '+100 steps');
      await settled(p, t);
      await set(p, t, 'seed', '4');
      await until(p, t, 'data-seed', 4);
      await settled(p, t);
      assert.equal(await num(p, t, 'data-step'), 100, 'replayed to the current step');
      assert.equal(await p.locator(t).getByLabel('seed').inputValue(), '4');
      await set(p, t, 'seed', null);
      await until(p, t, 'data-seed', 1);
      await settled(p, t);
    },
    'straight-length-m': async (p) => {
      const t = 'ekf-poisoned-web';
      await set(p, t, 'straight-length-m', '10');
      await until(p, t, 'data-straight-length-m', 10);
      await set(p, t, 'straight-length-m', null);
      await until(p, t, 'data-straight-length-m', 14);
      await settled(p, t);
    },
    'clutter-rate': async (p) => {
      const t = 'ekf-poisoned-web';
      await set(p, t, 'clutter-rate', '2');
      await until(p, t, 'data-clutter', 2);
      assert.equal(await p.locator(t).getByRole('slider', { name: 'Clutter' }).inputValue(), '2');
      await set(p, t, 'clutter-rate', null);
      await set(p, t, 'clutter', '1.5');
      await until(p, t, 'data-clutter', 1.5);
      // The canonical name wins over the alias.
      await set(p, t, 'clutter-rate', '0.25');
      await until(p, t, 'data-clutter', 0.25);
      for (const a of ['clutter', 'clutter-rate']) await set(p, t, a, null);
      await until(p, t, 'data-clutter', 0.5);
      await settled(p, t);
    },
    gate: async (p) => {
      const t = 'ekf-poisoned-web';
      await set(p, t, 'gate', '5.99');
      await until(p, t, 'data-gate', 5.99);
      assert.match(await shadowText(p, t, '.readouts'), /γ_gate \/ χ²_new 5\.99 \//);
      await set(p, t, 'gate', null);
      await until(p, t, 'data-gate', 9.21);
      await settled(p, t);
    },
    provisional: async (p) => {
      const t = 'ekf-poisoned-web';
      await set(p, t, 'provisional', 'false');
      await until(p, t, 'data-provisional', false);
      assert.equal(await p.locator(t).getByLabel('Provisional list').isChecked(), false);
      await set(p, t, 'provisional', null);
      await until(p, t, 'data-provisional', true);
      await settled(p, t);
    },
    association: async (p) => {
      const t = 'ekf-poisoned-web';
      await clickButton(p, t, 'Reset');
      await settled(p, t);
      for (let i = 0; i < 5; i++) await clickButton(p, t, '+100 steps');
      await settled(p, t);
      const keys = ['landmarks', 'duplicates', 'false-landmarks', 'unmapped-beacons', 'wrong-associations'];
      const counts = async (a) => Object.fromEntries(await Promise.all(keys.map(async (k) => [k, await num(p, t, `data-${a}-${k}`)])));
      const individual = await counts('individual');
      const jcbb = await counts('jcbb');
      assert.notDeepEqual(individual, jcbb, 'the two associations part ways on this world by step 500');
      assert.equal(await num(p, t, 'data-wrong-associations'), individual['wrong-associations']);
      await set(p, t, 'association', 'jcbb');
      await until(p, t, 'data-association', 'jcbb');
      await settled(p, t);
      assert.equal(await num(p, t, 'data-step'), 500, 'replayed to the current step');
      assert.equal(await p.locator(t).getByRole('combobox', { name: 'Association' }).inputValue(), 'jcbb');
      assert.equal(await num(p, t, 'data-wrong-associations'), jcbb['wrong-associations'], 'the map and its counters are JCBB’s');
      assert.deepEqual(await counts('individual'), individual, 'same world: the individual counters stand');
      assert.deepEqual(await counts('jcbb'), jcbb);
      await set(p, t, 'association', null);
      await until(p, t, 'data-association', 'individual');
      await clickButton(p, t, 'Reset');
      await settled(p, t);
    },
    laps: async (p) => {
      const t = 'ekf-poisoned-web';
      const three = await num(p, t, 'data-max-steps');
      await set(p, t, 'laps', '1');
      await until(p, t, 'data-max-steps', Math.round(three / 3));
      await set(p, t, 'laps', null);
      await until(p, t, 'data-max-steps', three);
    },
    speed: async (p) => {
      const t = 'ekf-poisoned-web';
      await set(p, t, 'speed', '1');
      await until(p, t, 'data-speed', 1);
      await set(p, t, 'speed', null);
      await until(p, t, 'data-speed', 10);
    },
    autoplay: { motion: true, run: (p) => autoplay(p, 'ekf-poisoned-web') },
    workers: async (p) => {
      const t = 'ekf-poisoned-web';
      await workersCap(t, 'Sweep gates', 'gate-sweep', bounce(t))(p);
      await waitState(p, t, ['ready']);
    },
  },
  'ekf-real-data': {
    mode: async (p) => {
      const t = 'ekf-real-data';
      await clickButton(p, t, '+60 s');
      await settled(p, t);
      await set(p, t, 'mode', 'unknown');
      await until(p, t, 'data-mode', 'unknown');
      assert.equal(await num(p, t, 'data-t'), 0, 'the replay restarts');
      assert.equal(await p.locator(t).getByLabel('Correspondences').inputValue(), 'unknown');
      // Before a frame there is no precision or recall to show: "—", not "0.0 %".
      const before = await shadowText(p, t, '.readouts');
      assert.match(before, /precision\s+—/);
      assert.match(before, /recall\s+—/);
      await clickButton(p, t, '+60 s');
      await settled(p, t);
      const later = await shadowText(p, t, '.readouts');
      assert.match(later, /precision\s+\d+\.\d%/);
      assert.match(later, /recall\s+\d+\.\d%/);
      await set(p, t, 'mode', null);
      await until(p, t, 'data-mode', 'known');
    },
    speed: async (p) => {
      const t = 'ekf-real-data';
      await set(p, t, 'speed', '100');
      await until(p, t, 'data-speed', 100);
      assert.equal(await p.locator(t).getByLabel('Speed').getAttribute('aria-valuetext'), '100×');
      await set(p, t, 'speed', null);
      await until(p, t, 'data-speed', 30);
    },
    src: async (p) => {
      const t = 'ekf-real-data';
      const first = await attr(p, t, 'data-src');
      const other = new URL('data/utias-compact.json?copy', chapter.url).href;
      const fetched = p.waitForRequest((r) => r.url() === other);
      await set(p, t, 'src', other);
      await fetched;
      await until(p, t, 'data-src', other);
      await waitState(p, t, ['ready']);
      await set(p, t, 'src', null);
      await until(p, t, 'data-src', first);
      await waitState(p, t, ['ready']);
    },
    autoplay: { motion: true, run: (p) => autoplay(p, 'ekf-real-data') },
  },
  'ekf-figures': {
    quick: async (p) => {
      const t = 'ekf-figures';
      const box = p.locator(t).getByLabel('Quick (fewer batches)');
      await set(p, t, 'quick', '');
      assert.equal(await box.isChecked(), true);
      await clickButton(p, t, 'Compute the table');
      await until(p, t, 'data-state', 'running');
      assert.equal(await attr(p, t, 'data-quick'), 'true');
      // Changed while the table is being computed, it starts again at the other setting.
      await set(p, t, 'quick', null);
      await until(p, t, 'data-quick', false);
      assert.equal(await box.isChecked(), false);
      assert.equal(await attr(p, t, 'data-state'), 'running');
      await clickButton(p, t, 'Stop');
      await until(p, t, 'data-state', 'ready');
    },
    autorun: {
      motion: true,
      run: async (p) => {
        const t = 'ekf-figures';
        await waitState(p, t, ['ready']);
        await set(p, t, 'quick', '');
        await set(p, t, 'autorun', '');
        await until(p, t, 'data-state', 'running');
        assert.equal(await attr(p, t, 'data-quick'), 'true');
        await clickButton(p, t, 'Stop');
        await until(p, t, 'data-state', 'ready');
        for (const a of ['autorun', 'quick']) await set(p, t, a, null);
      },
    },
    workers: async (p) => {
      const t = 'ekf-figures';
      await workersCap(t, 'Compute the table', 'figures', async (q) => {
        await clickButton(q, t, 'Stop');
        await until(q, t, 'data-state', 'ready');
      })(p);
    },
  },
};

/** Adding autoplay after load starts play; removing it pauses. */
async function autoplay(p, tag) {
  assert.notEqual(await attr(p, tag, 'data-playing'), 'true');
  await set(p, tag, 'autoplay', '');
  await until(p, tag, 'data-playing', true);
  await set(p, tag, 'autoplay', null);
  await until(p, tag, 'data-playing', false);
}

describe('every documented attribute', () => {
  test('follows the naming convention, and has an effect test here', () => {
    for (const el of ELEMENTS) {
      for (const a of el.attributes) {
        if (a.field) assert.equal(a.name, kebab(a.field), `${el.tag} ${a.name} sets ${a.field}`);
        assert.ok(EFFECTS[el.tag]?.[a.name], `${el.tag} ${a.name} has no effect test`);
      }
      assert.deepEqual(Object.keys(EFFECTS[el.tag]).sort(), el.attributes.map((a) => a.name).sort(), el.tag);
    }
  });

  for (const el of ELEMENTS) {
    for (const a of el.attributes) {
      const c = EFFECTS[el.tag]?.[a.name];
      if (!c || c.motion) continue;
      test(`${el.tag} ${a.name}: changed after load`, async () => {
        await c(w.page);
        await settled(w.page, el.tag);
      });
    }
  }

  test('the ones that start motion (autoplay, autorun), where motion is welcome', async () => {
    const m = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 } });
    // The page's loop lab autoplays: it is paused first, so adding autoplay is a change.
    await m.page.goto(chapter.url);
    // Loaded: playing already (running), or not yet.
    await waitState(m.page, 'ekf-loop-lab', ['ready', 'running']);
    await m.page.locator('ekf-loop-lab').evaluate((e) => e.removeAttribute('autoplay'));
    await until(m.page, 'ekf-loop-lab', 'data-playing', false);
    for (const el of ELEMENTS) {
      if (el.tag === 'ekf-real-data') {
        await m.page.locator(el.tag).scrollIntoViewIfNeeded();
        await waitState(m.page, el.tag, ['ready']);
      }
      for (const a of el.attributes) {
        const c = EFFECTS[el.tag][a.name];
        if (c.motion) await c.run(m.page);
      }
    }
    assert.deepEqual(m.problems, []);
    await m.context.close();
  });

  test('no console error on the way', () => assert.deepEqual(w.problems, []));
});

/** A value each type refuses. */
function invalidValues(a) {
  const t = a.type;
  switch (t.kind) {
    case 'number':
      return ['lots', String(t.max + 1), ...(t.integer ? [String(t.min + 0.5)] : [])];
    case 'stops':
      return ['3.5', 'fast'];
    case 'choice':
      return ['sideways'];
    case 'flag':
      return ['maybe'];
    case 'url':
      return [''];
  }
}

describe('an invalid value', () => {
  for (const el of ELEMENTS) {
    test(`${el.tag}: every attribute refuses an invalid value with a visible warning and a console.warn naming it and what it accepts`, async () => {
      const t = el.tag;
      for (const a of el.attributes) {
        for (const bad of invalidValues(a)) {
          const before = warnings.length;
          await set(w.page, t, a.name, bad);
          await w.page.waitForFunction(([t, n]) => document.querySelector(t).getAttribute('data-warnings')?.split(',').includes(n), [t, a.name]);
          const shown = await shadowText(w.page, t, '.warnings');
          const said = `${a.name}="${bad}" is not accepted: ${a.name} takes ${accepted(a)}.`;
          assert.ok(shown.includes(said), `${t}: shown "${shown}", wanted "${said}"`);
          const logged = warnings.slice(before).join('\n');
          assert.ok(logged.includes(`<${t}> ${said}`), `${t}: console.warn said "${logged}"`);
          await set(w.page, t, a.name, null);
          await w.page.waitForFunction(([t, n]) => !document.querySelector(t).getAttribute('data-warnings')?.split(',').includes(n), [t, a.name]);
          await settled(w.page, t);
        }
      }
      assert.equal(await w.page.locator(t).locator('.warnings').isVisible(), false, 'no warning left once the values are valid');
    });
  }

  test('falls back to the default, not a clamp: clutter="lots" is 0.5, gate="99" is 9.21', async () => {
    const t = 'ekf-poisoned-web';
    await set(w.page, t, 'clutter-rate', '2');
    await until(w.page, t, 'data-clutter', 2);
    await set(w.page, t, 'clutter-rate', 'lots');
    await until(w.page, t, 'data-clutter', 0.5);
    await set(w.page, t, 'gate', '99');
    await until(w.page, t, 'data-gate', 9.21);
    await settled(w.page, t);
    const shown = await shadowText(w.page, t, '.warnings');
    assert.match(shown, /clutter-rate="lots" is not accepted: clutter-rate takes a number in \[0, 3\] \(per step\)\. Using the default, 0\.5\./);
    // The default is the package's (data-gate above reads it: 9.21); the warning names where it comes from.
    assert.match(shown, /gate="99" is not accepted: gate takes a number in \[1, 25\]\. Using the default, the chapter’s γ_gate, the package’s runDefaults\(\)\.chapterGate\./);
    // From a valid value other than the default, an invalid one goes to the default.
    for (const [tag, name, good, bad, readout, dflt] of [
      ['ekf-loop-lab', 'straight-length-m', '30', '61', 'data-straight-length-m', 14],
      ['ekf-loop-lab', 'speed', '20', '3', 'data-speed', 10],
      ['ekf-nees-chart', 'straight-length-m', '30', '1', 'data-straight-length-m', 14],
      ['ekf-scaling-meter', 'max-ms', '50', '0', 'data-max-ms', 100],
      ['ekf-real-data', 'mode', 'unknown', 'sideways', 'data-mode', 'known'],
    ]) {
      await set(w.page, tag, name, good);
      await until(w.page, tag, readout, good);
      await set(w.page, tag, name, bad);
      await until(w.page, tag, readout, dflt);
      await set(w.page, tag, name, null);
      await settled(w.page, tag);
    }
    for (const a of ['clutter-rate', 'gate']) await set(w.page, t, a, null);
    await settled(w.page, t);
  });

  test('in the page source is warned about at load, under the name it was given', async () => {
    const p = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    const said = [];
    p.page.on('console', (m) => m.type() === 'warning' && said.push(m.text()));
    await p.page.goto(chapter.url);
    await p.page.evaluate(() => {
      const d = document.createElement('div');
      d.innerHTML = '<ekf-poisoned-web id="x" clutter="lots" gate="99" laps="0"></ekf-poisoned-web>';
      document.body.prepend(d);
    });
    await waitState(p.page, '#x', ['ready']);
    assert.equal(await attr(p.page, '#x', 'data-warnings'), 'clutter-rate,gate,laps');
    assert.equal(await num(p.page, '#x', 'data-clutter'), 0.5);
    assert.equal(await num(p.page, '#x', 'data-gate'), 9.21);
    assert.ok(said.some((s) => s.startsWith('<ekf-poisoned-web> clutter="lots" is not accepted: clutter takes a number in [0, 3]')), said.join('\n'));
    // What the element observes: every name and alias of its definitions.
    const observed = await p.page.evaluate(() => customElements.get('ekf-poisoned-web').observedAttributes);
    assert.deepEqual(observed, observedNames(ELEMENTS.find((e) => e.tag === 'ekf-poisoned-web')));
    await p.context.close();
  });
});
