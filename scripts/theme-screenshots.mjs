// Photographs the chapter's page for docs/, every widget having run once: in the light set
// (docs/widgets-light.jpg), in the dark set (docs/widgets-dark.jpg, the reader's system
// turned dark without a reload) and as printed (docs/print.jpg: print media at an A4
// page's width, controls gone, charts at the printed width). Needs web/dist built
// (bash scripts/test.d/60-web-build.sh).
//   node scripts/theme-screenshots.mjs
import { launch, root, startServer, waitState, watchedPage } from '../tests/browser/harness.mjs';
import { runEveryWidget } from '../tests/browser/theme-checks.mjs';

const TAGS = ['ekf-loop-lab', 'ekf-nees-chart', 'ekf-scaling-meter', 'ekf-poisoned-web', 'ekf-real-data', 'ekf-figures'];
const server = await startServer();
const browser = await launch();
try {
  const w = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce', colorScheme: 'light' });
  await w.page.goto(server.url);
  for (const t of TAGS) await waitState(w.page, t, ['ready', 'deferred']);
  await runEveryWidget(w.page);
  for (const scheme of ['light', 'dark']) {
    await w.page.emulateMedia({ colorScheme: scheme });
    await w.page.waitForFunction(([tags, s]) => tags.every((t) => document.querySelector(t).getAttribute('data-theme') === s), [TAGS, scheme]);
    await w.page.screenshot({ path: `${root}docs/widgets-${scheme}.jpg`, fullPage: true, type: 'jpeg', quality: 80 });
    console.log(`wrote docs/widgets-${scheme}.jpg`);
  }
  await w.page.emulateMedia({ colorScheme: 'light', media: 'print' });
  await w.page.setViewportSize({ width: 794, height: 1123 });
  await w.page.screenshot({ path: `${root}docs/print.jpg`, fullPage: true, type: 'jpeg', quality: 80 });
  console.log('wrote docs/print.jpg');
  if (w.problems.length) throw new Error(w.problems.join('; '));
} finally {
  await browser.close();
  await server.close();
}
