// The widgets in three real course-site hosts, each built from the packed package as its
// example's README says (tests/browser/hosts.mjs) and driven in Chromium:
//
// - VitePress: every page rendered on the server first (with the theme's plain
//   `import 'ekf-slam/widgets'`), Vue-bound properties (`:seed="3"`) and listeners
//   (`@ekf-run-done`), and client-side navigation between two pages and back;
// - React 19: props set as the elements' properties, `onekf-…` listeners, a re-render
//   with a new prop;
// - mdBook: plain tags and attributes in the Markdown, a module script listening, a
//   navigation between chapters.
//
// Each asserts the widgets defined and running with what the host gave them, the events
// heard with their results (the host's own text shows them), and no console error.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { rmSync } from 'node:fs';
import { HOSTS, driveLap, monteCarlo } from './hosts.mjs';
import { axeViolations, launch, num, outDir, waitState, watchedPage } from './harness.mjs';
import { pixelsOf } from './theme-checks.mjs';
import { defs } from '../../scripts/attribute-defs.mjs';
import { packPackage } from './scratch.mjs';

let browser;
let scratch;
let tgz;
const servers = [];

before(async () => {
  ({ scratch, tgz } = packPackage('ekf-hosts-'));
  browser = await launch();
});

after(async () => {
  await browser?.close();
  for (const s of servers) await s.close();
  if (scratch) rmSync(scratch, { recursive: true, force: true });
});

/** A page that records every `ekf-*` event reaching the document (they bubble and are
 * composed), and Vue's and React's warnings beside the console errors. */
async function hostPage() {
  const w = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
  w.page.on('console', (m) => {
    if (m.type() === 'warning' && /\[Vue warn\]|React/.test(m.text())) w.problems.push(`warning: ${m.text()}`);
  });
  await w.context.addInitScript(() => {
    window.__events = [];
    for (const name of ['ekf-state-change', 'ekf-run-start', 'ekf-run-progress', 'ekf-run-done', 'ekf-run-stop', 'ekf-lap', 'ekf-fault'])
      document.addEventListener(name, (e) => window.__events.push({ tag: e.target.localName, name, run: e.detail?.run, state: e.detail?.state }));
  });
  return w;
}

/** The events heard so far from `tag`, as `name` or `name:run`. */
const heard = (page, tag) => page.evaluate((t) => window.__events.filter((e) => e.tag === t).map((e) => (e.run ? `${e.name}:${e.run}` : e.name)), tag);

/** The loop lab's lap: the host's paragraph says what `ekf-lap` reported, and it is the lab's own readout. */
async function lapReported(page) {
  await driveLap(page, 'ekf-loop-lab');
  const text = await page.locator('#lap-report').textContent();
  const claimed = (100 * (await num(page, 'ekf-loop-lab', 'data-claimed-sigma'))).toFixed(1);
  assert.match(text, new RegExp(`^Lap 1 ended at step ${await num(page, 'ekf-loop-lab', 'data-steps-per-lap')}\\b`), text);
  assert.ok(text.includes(`${claimed} cm`), `${text} (claimed ${claimed} cm)`);
  assert.ok((await heard(page, 'ekf-loop-lab')).includes('ekf-lap'));
}

/** The widgets on the page, by tag. */
const widgetsOn = (page) => page.evaluate(() => [...new Set([...document.querySelectorAll('*')].map((e) => e.localName).filter((n) => n.startsWith('ekf-')))]);

/** The host's theme switched by `toDark()` / `toLight()` (its own way: a class on <html>,
 * its theme menu): every widget follows without a reload, the loop lab's map is drawn
 * again in the other set's ink, and axe finds nothing in either set (the widgets have run). */
async function followsTheTheme(page, toDark, toLight) {
  const tags = await widgetsOn(page);
  const truth = defs.COLOURS.find((c) => c.name === 'truth');
  const ink = async (c) => ((await page.$('ekf-loop-lab')) ? pixelsOf(page, 'ekf-loop-lab', 'canvas.view', c) : 1);
  for (const [scheme, turn] of [
    ['light', toLight],
    ['dark', toDark],
  ]) {
    await turn();
    await page.waitForFunction(([t, s]) => t.every((x) => document.querySelector(x).getAttribute('data-theme') === s), [tags, scheme]);
    assert.ok((await ink(truth[scheme])) > 0, `the map is drawn in the ${scheme} ink`);
    const v = await axeViolations(page, tags);
    assert.deepEqual(v, [], `${scheme}: ${v.join('\n')}`);
  }
}

/** The poisoned web's lap (play stops there: its laps are 1), reported by the host's
 * paragraph from the event's counters, which are the widget's own readouts. */
async function webReported(page) {
  await driveLap(page, 'ekf-poisoned-web');
  const text = await page.locator('#web-report').textContent();
  const [landmarks, falseLandmarks] = await Promise.all(['data-landmarks', 'data-false-landmarks'].map((a) => num(page, 'ekf-poisoned-web', a)));
  assert.equal(text, `After a lap: ${landmarks} landmarks, ${falseLandmarks} false.`);
}

describe('VitePress', () => {
  let site;
  before(async () => {
    site = await HOSTS.vitepress(scratch, tgz);
    servers.push(site);
  });

  test('the pages are rendered on the server with the theme’s plain import; the widgets run with Vue’s props and events; client-side navigation keeps them', async () => {
    // Rendered on the server: the tags with the attributes Vue rendered from its bindings.
    const html = await (await fetch(site.url)).text();
    assert.match(html, /<ekf-loop-lab seed="3" laps="1"><\/ekf-loop-lab>/);
    assert.match(html, /<ekf-nees-chart runs="12" seed="5"><\/ekf-nees-chart>/);
    const w = await hostPage();
    await w.page.goto(site.url);
    await waitState(w.page, 'ekf-loop-lab', ['ready']);
    assert.equal(await num(w.page, 'ekf-loop-lab', 'data-seed'), 3);
    const band = await monteCarlo(w.page);
    assert.equal(await w.page.locator('#band-report').textContent(), `The 12-run band is [${band[0]}, ${band[1]}].`);
    await lapReported(w.page);
    // VitePress's own dark switch: the class on <html> (its .dark sets color-scheme: dark).
    const htmlClass = (on) => () => w.page.evaluate((d) => document.documentElement.classList.toggle('dark', d), on);
    await followsTheTheme(w.page, htmlClass(true), htmlClass(false));
    await w.page.screenshot({ path: `${outDir}/host-vitepress-dark.png`, fullPage: true });
    await htmlClass(false)();
    // Client-side navigation: no reload (the marker stays), the next page's elements are
    // created by Vue in the browser and given their properties.
    await w.page.evaluate(() => (window.__stayed = true));
    await w.page.getByRole('link', { name: 'Association and clutter' }).first().click();
    await w.page.waitForURL(/association/);
    await w.page.waitForFunction(() => !document.querySelector('ekf-nees-chart') && document.querySelector('ekf-poisoned-web'));
    await waitState(w.page, 'ekf-poisoned-web', ['ready']);
    assert.equal(await w.page.evaluate(() => window.__stayed), true, 'navigated without a reload');
    const web = await w.page.$eval('ekf-poisoned-web', (e) => [e.seed, e.clutterRate, e.provisional, e.getAttribute('clutter-rate')]);
    assert.deepEqual(web, [4, 1, false, '1']);
    assert.equal(await num(w.page, 'ekf-poisoned-web', 'data-seed'), 4);
    assert.equal(await w.page.getAttribute('ekf-poisoned-web', 'data-provisional'), 'false');
    await waitState(w.page, 'ekf-loop-lab', ['ready']);
    assert.equal(await num(w.page, 'ekf-loop-lab', 'data-seed'), 7);
    await webReported(w.page);
    await followsTheTheme(w.page, htmlClass(true), htmlClass(false));
    await htmlClass(false)();
    await w.page.screenshot({ path: `${outDir}/host-vitepress-association.png`, fullPage: true });
    // And back: a new loop lab, bound to seed 3 again, and the chart's 12 runs.
    await w.page.getByRole('link', { name: 'The loop and its NEES' }).first().click();
    await w.page.waitForURL((u) => !/association/.test(u.pathname));
    // The new page's content replaces the old one's after the URL changes.
    await w.page.waitForFunction(() => !document.querySelector('ekf-poisoned-web') && document.querySelector('ekf-nees-chart'));
    await waitState(w.page, 'ekf-loop-lab', ['ready']);
    assert.equal(await num(w.page, 'ekf-loop-lab', 'data-seed'), 3);
    assert.equal(await w.page.$eval('ekf-nees-chart', (e) => e.runs), 12);
    assert.equal(await w.page.evaluate(() => window.__stayed), true);
    await w.page.screenshot({ path: `${outDir}/host-vitepress.png`, fullPage: true });
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });
});

describe('React 19', () => {
  let site;
  before(async () => {
    site = await HOSTS.react(scratch, tgz);
    servers.push(site);
  });

  test('props become the elements’ properties, onekf-… props hear their events, a new prop re-runs the lab', async () => {
    const w = await hostPage();
    await w.page.goto(site.url);
    await waitState(w.page, 'ekf-loop-lab', ['ready']);
    // React set them as properties (the element has them), not as text.
    assert.deepEqual(await w.page.$eval('ekf-loop-lab', (e) => [e.seed, e.laps, e.getAttribute('seed')]), [3, 1, '3']);
    assert.equal(await num(w.page, 'ekf-loop-lab', 'data-seed'), 3);
    const band = await monteCarlo(w.page);
    assert.equal(await w.page.locator('#band-report').textContent(), `The 12-run band is [${band[0]}, ${band[1]}].`);
    await lapReported(w.page);
    // The page declares no color-scheme: the widgets follow the reader's system.
    await followsTheTheme(
      w.page,
      () => w.page.emulateMedia({ colorScheme: 'dark' }),
      () => w.page.emulateMedia({ colorScheme: 'light' }),
    );
    // A re-render with another seed: the property changes and the lab restarts on it.
    await w.page.click('#next-seed');
    await w.page.waitForFunction(() => document.querySelector('ekf-loop-lab').getAttribute('data-seed') === '4');
    assert.equal(await num(w.page, 'ekf-loop-lab', 'data-step'), 0);
    await w.page.screenshot({ path: `${outDir}/host-react.png`, fullPage: true });
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });
});

describe('mdBook', () => {
  let site;
  before(async () => {
    site = await HOSTS.mdbook(scratch, tgz);
    servers.push(site);
  });

  test('tags and attributes in the Markdown, a module script hearing the events, a second chapter', async () => {
    const w = await hostPage();
    await w.page.goto(`${site.url}loop.html`);
    await waitState(w.page, 'ekf-loop-lab', ['ready']);
    assert.equal(await num(w.page, 'ekf-loop-lab', 'data-seed'), 3);
    const band = await monteCarlo(w.page);
    assert.equal(await w.page.locator('#band-report').textContent(), `The 12-run band is [${band[0]}, ${band[1]}].`);
    await lapReported(w.page);
    await w.page.screenshot({ path: `${outDir}/host-mdbook.png`, fullPage: true });
    // mdBook's theme menu: Coal (dark), then Light again.
    const theme = (name) => async () => {
      if (!(await w.page.locator(`#mdbook-theme-${name}`).isVisible())) await w.page.locator('#mdbook-theme-toggle').click();
      await w.page.locator(`#mdbook-theme-${name}`).click();
      await w.page.waitForFunction((n) => document.documentElement.classList.contains(n), name);
    };
    await followsTheTheme(w.page, theme('coal'), theme('light'));
    await theme('navy')();
    await w.page.waitForFunction(() => document.querySelector('ekf-loop-lab').getAttribute('data-theme') === 'dark');
    await w.page.screenshot({ path: `${outDir}/host-mdbook-navy.png`, fullPage: true });
    await theme('light')();
    // The next chapter, by mdBook's own link (a page load).
    await w.page.getByRole('link', { name: 'Next chapter' }).last().click();
    await w.page.waitForURL(/association\.html/);
    await waitState(w.page, 'ekf-poisoned-web', ['ready']);
    assert.deepEqual(await w.page.$eval('ekf-poisoned-web', (e) => [e.seed, e.clutterRate, e.provisional]), [4, 1, false]);
    await webReported(w.page);
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });
});
