// Photographs the three example course sites for docs/ (docs/host-vitepress.png,
// docs/host-react.png, docs/host-mdbook.png): each built from the packed package as the
// browser tests build it (tests/browser/hosts.mjs), its loop lab driven through a lap and
// its NEES chart's Monte Carlo run, so the picture shows the widgets at work in the host.
// Needs pkg/ with its widgets (bash scripts/build-pkg.sh) and mdBook (scripts/setup.sh).
//   node scripts/host-screenshots.mjs
import { rmSync } from 'node:fs';
import { HOSTS, driveLap, monteCarlo } from '../tests/browser/hosts.mjs';
import { launch, root, waitState, watchedPage } from '../tests/browser/harness.mjs';
import { packPackage } from '../tests/browser/scratch.mjs';

const { scratch, tgz } = packPackage('ekf-host-shots-');
const browser = await launch();
try {
  for (const [name, path] of [
    ['vitepress', ''],
    ['react', ''],
    ['mdbook', 'loop.html'],
  ]) {
    const site = await HOSTS[name](scratch, tgz);
    try {
      const w = await watchedPage(browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
      await w.page.goto(`${site.url}${path}`);
      await waitState(w.page, 'ekf-loop-lab', ['ready']);
      await monteCarlo(w.page);
      await driveLap(w.page, 'ekf-loop-lab');
      const file = `${root}docs/host-${name}.png`;
      await w.page.screenshot({ path: file, fullPage: true });
      if (w.problems.length) throw new Error(`${name}: ${w.problems.join('; ')}`);
      console.log(`wrote ${file}`);
      await w.context.close();
    } finally {
      await site.close();
    }
  }
} finally {
  await browser.close();
  rmSync(scratch, { recursive: true, force: true });
}
