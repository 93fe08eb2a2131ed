// Writes the README's pictures of the two sweeps, at desktop width and at 390 px: the
// loop lab's seed pool (exercise 4: claimed σ against actual error, a point per seed,
// honest and diagonal-only) and the NEES chart's loop-length sweep (exercise 5, the
// package's default batches, as the README's F4). Not a test; run it after
// `npm run web:build`:
//   node scripts/sweep-screenshots.mjs
import { writeFileSync, mkdirSync } from 'node:fs';
import { clickButton, launch, pngStats, root, startServer, waitState, watchedPage } from '../tests/browser/harness.mjs';

const server = await startServer();
const browser = await launch();
const done = (page, tag, name) =>
  page.waitForFunction(([t, n]) => ['done', 'error'].includes(document.querySelector(t).getAttribute(n)), [tag, name], { timeout: 600000, polling: 200 });
try {
  mkdirSync(`${root}docs`, { recursive: true });
  for (const [suffix, viewport] of [
    ['', { width: 1100, height: 900 }],
    ['-390', { width: 390, height: 844 }],
  ]) {
    const w = await watchedPage(browser, { viewport, deviceScaleFactor: suffix ? 2 : 1, reducedMotion: 'reduce' });
    await w.page.goto(server.url);
    for (const tag of ['ekf-loop-lab', 'ekf-nees-chart']) await waitState(w.page, tag, ['ready']);
    await w.page.locator('ekf-loop-lab').getByRole('button', { name: /^Pool \d+ seeds$/ }).click();
    // The sweep runs the package's default batches (the Batches field starts on them).
    await clickButton(w.page, 'ekf-nees-chart', 'Sweep loop lengths');
    await done(w.page, 'ekf-loop-lab', 'data-pool-state');
    await done(w.page, 'ekf-nees-chart', 'data-sweep-state');
    for (const [tag, part, name] of [
      ['ekf-loop-lab', '.pool', 'loop-pool'],
      ['ekf-nees-chart', '.sweep', 'nees-sweep'],
    ]) {
      const png = await w.page.locator(`${tag} ${part}`).screenshot();
      if (pngStats(png).distinct < 32) throw new Error(`${name}${suffix}: blank screenshot`);
      writeFileSync(`${root}docs/${name}${suffix}.png`, png);
      console.log(`docs/${name}${suffix}.png: ${png.length} bytes`);
    }
    if (w.problems.length) throw new Error(w.problems.join('\n'));
    await w.context.close();
  }
} finally {
  await browser.close();
  await server.close();
}
