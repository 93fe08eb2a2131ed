// What the theme and audit tests share: WCAG contrast of two CSS colours, pixels of a
// widget's canvas, and a drive that makes every widget of the chapter's page run once.
import { clickButton, num, settled, waitRun, waitState } from './harness.mjs';

/** [r, g, b] of a colour as a custom property holds it: #rgb, #rrggbb or rgb()/rgba(). */
export function rgbOf(colour) {
  const c = colour.trim();
  let m = c.match(/^#([0-9a-f]{3}|[0-9a-f]{6})$/i);
  if (m) {
    const h = m[1].length === 3 ? [...m[1]].map((x) => x + x).join('') : m[1];
    return [0, 2, 4].map((i) => parseInt(h.slice(i, i + 2), 16));
  }
  m = c.match(/^rgba?\(([^)]*)\)$/);
  if (m) return m[1].split(/[\s,/]+/).slice(0, 3).map(Number);
  throw new Error(`not a colour this test reads: ${colour}`);
}

/** WCAG 2's contrast ratio of two colours. */
export function contrast(a, b) {
  const lum = (c) => {
    const [r, g, bl] = rgbOf(c).map((v) => {
      const s = v / 255;
      return s <= 0.03928 ? s / 12.92 : ((s + 0.055) / 1.055) ** 2.4;
    });
    return 0.2126 * r + 0.7152 * g + 0.0722 * bl;
  };
  const [hi, lo] = [lum(a), lum(b)].sort((x, y) => y - x);
  return (hi + 0.05) / (lo + 0.05);
}

/** How many pixels of the widget's canvas `selector` are within `tol` of `colour`. */
export const pixelsOf = (page, tag, selector, colour, tol = 12) =>
  page.$eval(
    tag,
    (e, [sel, rgb, t]) => {
      const c = e.shadowRoot.querySelector(sel);
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4)
        if (d[i + 3] > 200 && Math.abs(d[i] - rgb[0]) <= t && Math.abs(d[i + 1] - rgb[1]) <= t && Math.abs(d[i + 2] - rgb[2]) <= t) n++;
      return n;
    },
    [selector, rgbOf(colour), tol],
  );

/** Waits until the shadow root of `tag` holds `selector`. */
const until = (page, tag, selector, timeout = 120000) =>
  page.waitForFunction(([t, s]) => !!document.querySelector(t).shadowRoot.querySelector(s), [tag, selector], { timeout, polling: 100 });

/** Removes the element and puts it back: what it runs stops, what it drew stays. */
const bounce = (page, tag) =>
  page.$eval(tag, (e) => {
    const [parent, next] = [e.parentNode, e.nextSibling];
    e.remove();
    parent.insertBefore(e, next);
  });

/** Every widget of the chapter's page runs once, on small settings, so that each of its
 * charts, tables and readouts holds data: the loop lab a stretch of the lap and its pool,
 * the NEES chart a Monte Carlo and its sweep, the meter a measurement, the poisoned web a
 * stretch and the first points of both sweeps, the figure table its first rows, the real
 * run a minute. */
export async function runEveryWidget(page) {
  const LAB = 'ekf-loop-lab';
  await waitState(page, LAB, ['ready']);
  await clickButton(page, LAB, '+100 steps');
  await settled(page, LAB);
  await page.locator(LAB).getByRole('button', { name: /^Pool \d+ seeds$/ }).click();
  await waitRun(page, LAB, 'pool', ['done'], 60000);

  const NEES = 'ekf-nees-chart';
  await page.$eval(NEES, (e) => (e.runs = 2));
  await clickButton(page, NEES, 'Run Monte Carlo');
  await waitRun(page, NEES, 'monte-carlo', ['done'], 60000);
  await page.locator(NEES).getByLabel('Batches', { exact: true }).selectOption('3');
  await clickButton(page, NEES, 'Sweep loop lengths');
  await waitRun(page, NEES, 'sweep', ['done'], 180000);

  const METER = 'ekf-scaling-meter';
  await page.$eval(METER, (e) => (e.maxN = 30));
  await clickButton(page, METER, 'Measure');
  await waitRun(page, METER, 'measurement', ['done'], 60000);

  const WEB = 'ekf-poisoned-web';
  await clickButton(page, WEB, '+100 steps');
  await settled(page, WEB);
  await clickButton(page, WEB, 'Sweep gates');
  await clickButton(page, WEB, 'Sweep clutter');
  await until(page, WEB, 'section.sweep:nth-of-type(1) table');
  await until(page, WEB, 'section.sweep:nth-of-type(2) table');
  await bounce(page, WEB);

  const FIG = 'ekf-figures';
  await page.locator(FIG).getByLabel('Quick (fewer batches)').check();
  await clickButton(page, FIG, 'Compute the table');
  await page.waitForFunction((t) => Number(document.querySelector(t).getAttribute('data-rows-done')) > 0, FIG, { timeout: 120000 });
  await clickButton(page, FIG, 'Stop');

  const REAL = 'ekf-real-data';
  await page.locator(REAL).scrollIntoViewIfNeeded();
  await waitState(page, REAL, ['ready']);
  await clickButton(page, REAL, '+60 s');
  await settled(page, REAL);
  if ((await num(page, REAL, 'data-t')) < 60) throw new Error('the real run did not advance');
  await page.evaluate(() => window.scrollTo(0, 0));
}
