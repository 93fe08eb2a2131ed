// Every reader's page: the chapter's widgets in the light and in the dark set, on our own
// page (the example hosts get the same in hosts.test.mjs).
//
// - axe-core (WCAG 2.0–2.2 A/AA and best practice, through the open shadow roots) finds
//   nothing, in light and in dark, after every widget has run once (its runs and charts
//   holding data);
// - every colour meets its contrast — text ≥ 4.5:1, lines, ellipses, marks and the
//   heatmap's ends ≥ 3:1 — computed from the custom properties as the elements resolve them;
// - the widgets follow a change of the page's theme without a reload: a canvas pixel and a
//   button's colours change;
// - printed, the charts fit their boxes, the controls are gone, the colours are kept;
// - keyboard alone operates every control and reaches each result, and under reduced
//   motion nothing starts by itself while Play still plays.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import { defs } from '../../scripts/attribute-defs.mjs';
import { axeViolations, chapterSession, clickButton, num, outDir, settled, waitRun, waitState, watchedPage } from './harness.mjs';
import { contrast, pixelsOf, runEveryWidget } from './theme-checks.mjs';

const { ELEMENTS, COLOURS } = defs;
const TAGS = ELEMENTS.map((e) => e.tag);

const chapter = chapterSession();

describe('the light and the dark set', () => {
  // One page whose widgets have all run once, audited in light, then turned dark (as a
  // reader's system would) and audited again, then printed.
  let w;
  before(async () => {
    w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce', colorScheme: 'light' });
    await w.page.goto(chapter.url);
    for (const t of TAGS) await waitState(w.page, t, ['ready', 'deferred']);
    await runEveryWidget(w.page);
  });
  after(() => w.context.close());

  for (const scheme of ['light', 'dark']) {
    test(`${scheme}: every widget takes it; every colour meets its contrast; axe finds no violation`, async () => {
      await w.page.emulateMedia({ colorScheme: scheme });
      await w.page.waitForFunction(([tags, s]) => tags.every((t) => document.querySelector(t).getAttribute('data-theme') === s), [TAGS, scheme]);
      for (const t of TAGS) {
        const values = await w.page.$eval(t, (e, names) => Object.fromEntries(names.map((n) => [n, getComputedStyle(e).getPropertyValue(`--_${n}`).trim()])), COLOURS.map((c) => c.name));
        for (const c of COLOURS) {
          if (c.kind === 'surface') continue;
          const need = c.kind === 'text' ? 4.5 : 3;
          // Text is read on the widget's background and on its drawings' surface.
          for (const on of c.on ? [c.on] : ['bg', 'surface']) {
            const r = contrast(values[c.name], values[on]);
            assert.ok(r >= need, `${t}: --ekf-${c.name} ${values[c.name]} on --ekf-${on} ${values[on]}: ${r.toFixed(2)}:1 < ${need}:1`);
          }
        }
        // The heatmap's ends against its middle, where they meet it.
        for (const end of ['anti', 'corr']) assert.ok(contrast(values[end], values['heat-mid']) >= 3, `${t}: heatmap ${end} on its middle`);
      }
      const v = await axeViolations(w.page, TAGS);
      assert.deepEqual(v, [], v.join('\n'));
      writeFileSync(`${outDir}/page-${scheme}.png`, await w.page.screenshot({ fullPage: true }));
      assert.deepEqual(w.problems, []);
    });
  }

  test('printed: the charts fit their boxes, the controls are gone, the colours kept; a PDF is made', async () => {
    await w.page.emulateMedia({ colorScheme: 'light' });
    // The width of an A4 page at 96 dpi less its margins: narrower than the charts were drawn.
    await w.page.setViewportSize({ width: 700, height: 900 });
    await w.page.emulateMedia({ media: 'print' });
    const layout = await w.page.evaluate(
      (tags) =>
        tags.flatMap((t) => {
          const root = document.querySelector(t).shadowRoot;
          const charts = [...root.querySelectorAll('.uplot')].map((u) => {
            const box = u.parentElement.getBoundingClientRect();
            const canvas = u.querySelector('canvas').getBoundingClientRect();
            return { t, kind: 'chart', box: box.width, canvas: canvas.width, left: canvas.left - box.left };
          });
          const controls = [...root.querySelectorAll('.controls')].map((c) => ({ t, kind: 'controls', shown: getComputedStyle(c).display !== 'none' }));
          const swatch = root.querySelector('.sw');
          const adjust = swatch ? getComputedStyle(swatch).printColorAdjust : 'exact';
          return [...charts, ...controls, { t, kind: 'colours', adjust }];
        }),
      TAGS,
    );
    const charts = layout.filter((l) => l.kind === 'chart');
    assert.ok(charts.length >= 6, `${charts.length} charts drawn`);
    for (const c of charts) assert.ok(c.canvas <= c.box + 0.5 && c.left >= -0.5, `${c.t}: a chart ${c.canvas} px wide in a box of ${c.box} px`);
    for (const c of layout.filter((l) => l.kind === 'controls')) assert.equal(c.shown, false, `${c.t}: controls printed`);
    for (const c of layout.filter((l) => l.kind === 'colours')) assert.equal(c.adjust, 'exact', `${c.t}: print-color-adjust`);
    const pdf = await w.page.pdf({ format: 'A4' });
    writeFileSync(`${outDir}/page.pdf`, pdf);
    assert.ok(pdf.length > 100000, `${pdf.length} bytes of PDF`);
    await w.page.emulateMedia({ media: 'screen' });
  });
});

describe('a change of the page’s theme', () => {
  test('reaches the widgets without a reload: the map is drawn again in the other set, the buttons change colour, and back', async () => {
    const w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce', colorScheme: 'light' });
    await w.page.goto(chapter.url);
    const LAB = 'ekf-loop-lab';
    await waitState(w.page, LAB, ['ready']);
    await clickButton(w.page, LAB, '+100 steps');
    await settled(w.page, LAB);
    // The beacons and the true robot are drawn in --ekf-truth: count the map's pixels of
    // the light set's value and of the dark set's.
    const truth = COLOURS.find((c) => c.name === 'truth');
    const look = async () => ({
      theme: await w.page.getAttribute(LAB, 'data-theme'),
      lightInk: await pixelsOf(w.page, LAB, 'canvas.view', truth.light),
      darkInk: await pixelsOf(w.page, LAB, 'canvas.view', truth.dark),
      button: await w.page.locator(LAB).getByRole('button', { name: 'Reset' }).evaluate((b) => [getComputedStyle(b).color, getComputedStyle(b).backgroundColor]),
    });
    const light = await look();
    // The reader's system turns dark: the page (color-scheme: light dark) follows, so do the widgets.
    await w.page.emulateMedia({ colorScheme: 'dark' });
    await w.page.waitForFunction((t) => document.querySelector(t).getAttribute('data-theme') === 'dark', LAB);
    const dark = await look();
    // The page then says light itself (as a site's light theme does): light, whatever the system prefers.
    await w.page.evaluate(() => (document.documentElement.style.colorScheme = 'light'));
    await w.page.waitForFunction((t) => document.querySelector(t).getAttribute('data-theme') === 'light', LAB);
    const back = await look();
    assert.ok(light.lightInk > 30 && light.darkInk === 0, `light: ${JSON.stringify(light)}`);
    assert.ok(dark.darkInk > 30 && dark.lightInk === 0, `dark: ${JSON.stringify(dark)}`);
    assert.deepEqual(back, light, 'back to light as it was');
    assert.notDeepEqual(dark.button, light.button, 'the buttons change with it');
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });
});

describe('keyboard and motion', () => {
  test('keyboard alone: every control is reached by Tab, buttons answer Space and Enter, sliders their arrows, and each result shows', async () => {
    const w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await w.page.goto(chapter.url);
    for (const t of TAGS) await waitState(w.page, t, ['ready', 'deferred']);
    // Every enabled control of every widget, as the shadow roots hold them.
    const controls = await w.page.evaluate((tags) =>
      tags.flatMap((t) =>
        [...document.querySelector(t).shadowRoot.querySelectorAll('button, input, select, [tabindex="0"]')]
          .filter((c) => !c.disabled && c.getClientRects().length)
          .map((c) => `${t} ${c.localName}:${c.getAttribute('aria-label') ?? c.closest('label')?.textContent?.trim().slice(0, 30) ?? c.textContent?.trim().slice(0, 30) ?? ''}`),
      ),
    TAGS);
    // Tab from the top of the page: the focus visits each of them, in the widgets' order.
    const wanted = new Set(controls);
    const visited = new Set();
    await w.page.locator('body').focus();
    for (let i = 0; i < 500 && [...wanted].some((c) => !visited.has(c)); i++) {
      await w.page.keyboard.press('Tab');
      const at = await w.page.evaluate(() => {
        let e = document.activeElement;
        const host = e?.localName?.startsWith('ekf-') ? e.localName : null;
        if (!host) return null;
        e = e.shadowRoot.activeElement;
        return e ? `${host} ${e.localName}:${e.getAttribute('aria-label') ?? e.closest('label')?.textContent?.trim().slice(0, 30) ?? e.textContent?.trim().slice(0, 30) ?? ''}` : null;
      });
      if (at) visited.add(at);
    }
    const missed = [...wanted].filter((c) => !visited.has(c));
    assert.deepEqual(missed, [], `not reached by Tab: ${missed.join(', ')}`);

    // Operated from the keyboard: focus each and press what a keyboard user presses.
    const focus = (tag, role, name) => w.page.locator(tag).getByRole(role, { name, exact: true }).focus();
    const LAB = 'ekf-loop-lab';
    await focus(LAB, 'button', '+100 steps');
    await w.page.keyboard.press('Enter');
    await settled(w.page, LAB);
    assert.equal(await num(w.page, LAB, 'data-step'), 100);
    await focus(LAB, 'button', 'Step');
    await w.page.keyboard.press('Space');
    await settled(w.page, LAB);
    assert.equal(await num(w.page, LAB, 'data-step'), 101);
    await w.page.locator(LAB).getByRole('slider', { name: 'Speed' }).focus();
    const speed = await num(w.page, LAB, 'data-speed');
    await w.page.keyboard.press('ArrowRight');
    assert.ok((await num(w.page, LAB, 'data-speed')) > speed, 'ArrowRight speeds up');
    await w.page.keyboard.press('Home');
    assert.equal(await num(w.page, LAB, 'data-speed'), 1);
    await w.page.locator(LAB).getByRole('checkbox', { name: 'Diagonal only (cut the correlations)' }).focus();
    await w.page.keyboard.press('Space');
    await w.page.waitForFunction((t) => document.querySelector(t).getAttribute('data-diagonal-only') === 'true', LAB);
    await w.page.locator(LAB).getByRole('button', { name: /^Pool \d+ seeds$/ }).focus();
    await w.page.keyboard.press('Enter');
    await waitRun(w.page, LAB, 'pool', ['done'], 60000);
    // The result is where the keyboard reaches it: the pool's readouts.
    assert.match(await w.page.locator(LAB).locator('.pool-readouts').innerText(), /Pooled over \d+ seeds/);

    const NEES = 'ekf-nees-chart';
    await w.page.locator(NEES).getByRole('spinbutton', { name: 'Runs M' }).focus();
    await w.page.keyboard.press('Control+A');
    await w.page.keyboard.type('6');
    await w.page.keyboard.press('Tab');
    await w.page.locator(NEES).getByRole('slider', { name: 'Loop length' }).focus();
    await w.page.keyboard.press('ArrowLeft');
    await waitRun(w.page, NEES, 'monte-carlo', ['done'], 60000);
    assert.equal(await num(w.page, NEES, 'data-runs'), 6);
    assert.equal(await num(w.page, NEES, 'data-loop-length'), 13);
    await focus(NEES, 'button', 'Run Monte Carlo');
    await w.page.keyboard.press('Space');
    await waitRun(w.page, NEES, 'monte-carlo', ['done'], 60000);
    assert.match(await w.page.locator(NEES).locator('.readouts').first().innerText(), /6-run band \[/);

    const METER = 'ekf-scaling-meter';
    await w.page.$eval(METER, (e) => (e.maxN = 20));
    await focus(METER, 'button', 'Measure');
    await w.page.keyboard.press('Enter');
    await waitRun(w.page, METER, 'measurement', ['done'], 60000);
    assert.match(await w.page.locator(METER).locator('.readouts').innerText(), /fitted exponent/);

    const WEB = 'ekf-poisoned-web';
    await focus(WEB, 'button', '20');
    await w.page.keyboard.press('Enter');
    await w.page.waitForFunction((t) => document.querySelector(t).getAttribute('data-gate') === '20', WEB);
    await focus(WEB, 'button', '+100 steps');
    await w.page.keyboard.press('Space');
    await settled(w.page, WEB);
    // The event log scrolls from the keyboard: it is focusable, with a name.
    await w.page.locator(WEB).getByRole('log').focus();
    assert.match(await w.page.locator(WEB).getByRole('log').innerText(), /\S/);

    const FIG = 'ekf-figures';
    await w.page.locator(FIG).getByRole('checkbox', { name: 'Quick (fewer batches)' }).focus();
    await w.page.keyboard.press('Space');
    await focus(FIG, 'button', 'Compute the table');
    await w.page.keyboard.press('Enter');
    await w.page.waitForFunction((t) => Number(document.querySelector(t).getAttribute('data-rows-done')) > 0, FIG, { timeout: 60000 });
    await focus(FIG, 'button', 'Stop');
    await w.page.keyboard.press('Enter');
    await waitRun(w.page, FIG, 'figures', ['stopped']);

    const REAL = 'ekf-real-data';
    await w.page.locator(REAL).scrollIntoViewIfNeeded();
    await waitState(w.page, REAL, ['ready']);
    await focus(REAL, 'button', '+60 s');
    await w.page.keyboard.press('Enter');
    await settled(w.page, REAL);
    assert.ok((await num(w.page, REAL, 'data-t')) >= 60);
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });

  test('under reduced motion nothing starts by itself, and Play still plays', async () => {
    const w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    await w.page.goto(chapter.url);
    const LAB = 'ekf-loop-lab';
    await waitState(w.page, LAB, ['ready']);
    // The page asks the loop lab to autoplay; under reduced motion it does not.
    assert.equal(await w.page.getAttribute(LAB, 'autoplay'), '');
    await w.page.waitForTimeout(500);
    assert.equal(await num(w.page, LAB, 'data-step'), 0);
    await clickButton(w.page, LAB, 'Play');
    await w.page.waitForFunction((t) => Number(document.querySelector(t).getAttribute('data-step')) > 5, LAB);
    assert.equal(await w.page.getAttribute(LAB, 'data-state'), 'running');
    await clickButton(w.page, LAB, 'Pause');
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });
});
