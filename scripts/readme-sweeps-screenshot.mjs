// Writes the README's pictures of the poisoned web's sweeps and of the figure table
// computed in the browser: docs/gate-sweep.png and docs/clutter-sweep.png (desktop),
// docs/gate-sweep-390.png and docs/clutter-sweep-390.png (a 390 px phone), and
// docs/figures.png (the full table). Not a test; run it after `npm run web:build`
// (about two minutes):
//   node scripts/readme-sweeps-screenshot.mjs
import { writeFileSync, mkdirSync } from 'node:fs';
import { clickButton, launch, pngStats, root, startServer, waitRun, waitState, watchedPage } from '../tests/browser/harness.mjs';

const el = 'ekf-poisoned-web';
const server = await startServer();
const browser = await launch();
const save = (name, png) => {
  if (pngStats(png).distinct < 64) throw new Error(`${name}: blank screenshot`);
  writeFileSync(`${root}docs/${name}`, png);
  console.log(`docs/${name}: ${png.length} bytes`);
};
try {
  mkdirSync(`${root}docs`, { recursive: true });
  const w = await watchedPage(browser, { viewport: { width: 1100, height: 900 }, reducedMotion: 'reduce' });
  await w.page.goto(server.url);
  await waitState(w.page, el, ['ready']);
  const done = (name, timeout) =>
    w.page.waitForFunction(([s, a]) => document.querySelector(s).getAttribute(a) === 'done', [el, `data-${name}-sweep-state`], { timeout });
  await clickButton(w.page, el, 'Sweep gates');
  await clickButton(w.page, el, 'Sweep clutter');
  await done('gate', 300000);
  await done('clutter', 600000);
  const section = (text) => w.page.locator(el).locator('section.sweep', { hasText: text });
  save('gate-sweep.png', await section('Exercise 6').screenshot());
  save('clutter-sweep.png', await section('Exercise 7').screenshot());
  await w.page.setViewportSize({ width: 390, height: 844 });
  await w.page.waitForTimeout(400);
  save('gate-sweep-390.png', await section('Exercise 6').screenshot());
  save('clutter-sweep-390.png', await section('Exercise 7').screenshot());
  await w.page.setViewportSize({ width: 1100, height: 900 });
  const f = 'ekf-figures';
  await w.page.locator(f).scrollIntoViewIfNeeded();
  await waitState(w.page, f, ['ready']);
  await clickButton(w.page, f, 'Compute the table');
  await waitRun(w.page, f, 'figures', ['done'], 900000);
  save('figures.png', await w.page.locator(f).screenshot());
  if (w.problems.length) throw new Error(w.problems.join('\n'));
} finally {
  await browser.close();
  await server.close();
}
