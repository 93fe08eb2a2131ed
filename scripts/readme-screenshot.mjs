// Writes docs/page.png, the README's picture of the chapter's page: every widget driven
// to a telling state (the loop just closed, a finished Monte Carlo of the three
// linearizations on the 20 m loop, a full scaling run, three hundred steps of the poisoned
// web, ten minutes of the real run). Not a test; run it after `npm run web:build`:
//   node scripts/readme-screenshot.mjs
import { writeFileSync, mkdirSync } from 'node:fs';
import { clickButton, launch, pngStats, root, settled, startServer, waitRun, waitState, watchedPage } from '../tests/browser/harness.mjs';

const server = await startServer();
const browser = await launch();
try {
  const w = await watchedPage(browser, { viewport: { width: 1100, height: 900 }, reducedMotion: 'reduce' });
  await w.page.goto(server.url);
  for (const tag of ['ekf-loop-lab', 'ekf-nees-chart', 'ekf-scaling-meter', 'ekf-poisoned-web', 'ekf-real-data'])
    await waitState(w.page, tag, ['ready', 'deferred']);
  for (let i = 0; i < 4; i++) await clickButton(w.page, 'ekf-loop-lab', '+100 steps');
  await settled(w.page, 'ekf-loop-lab');
  // The NEES chart with the chapter's first exit: the three linearizations on F7's 20 m loop.
  await w.page.locator('ekf-nees-chart').evaluate((host) => {
    const input = host.shadowRoot.querySelector('input[type=range]');
    input.value = '20';
    input.dispatchEvent(new Event('input'));
  });
  await w.page.locator('ekf-nees-chart').getByLabel('Compare linearizations').check();
  await clickButton(w.page, 'ekf-scaling-meter', 'Measure');
  for (let i = 0; i < 3; i++) await clickButton(w.page, 'ekf-poisoned-web', '+100 steps');
  await settled(w.page, 'ekf-poisoned-web');
  // The real run loads once its widget is near the viewport.
  await w.page.locator('ekf-real-data').scrollIntoViewIfNeeded();
  await waitState(w.page, 'ekf-real-data', ['ready']);
  for (let i = 0; i < 10; i++) await clickButton(w.page, 'ekf-real-data', '+60 s');
  await settled(w.page, 'ekf-real-data');
  await waitRun(w.page, 'ekf-nees-chart', 'monte-carlo', ['done'], 180000);
  await waitRun(w.page, 'ekf-scaling-meter', 'measurement', ['done'], 300000);
  const png = await w.page.screenshot({ fullPage: true });
  if (w.problems.length) throw new Error(w.problems.join('\n'));
  if (pngStats(png).distinct < 64) throw new Error('blank screenshot');
  mkdirSync(`${root}docs`, { recursive: true });
  writeFileSync(`${root}docs/page.png`, png);
  console.log(`docs/page.png: ${png.length} bytes`);
} finally {
  await browser.close();
  await server.close();
}
