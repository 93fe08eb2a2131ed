// The example course sites (examples/vitepress-site, react-page, mdbook), each built as its
// README says from a copy with the packed package installed, and served: used by the
// hosts' browser tests and by the script that photographs them for docs/.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { cpSync, existsSync, readFileSync } from 'node:fs';
import { homedir } from 'node:os';
import { join } from 'node:path';
import { build as viteBuild } from 'vite';
import { clickButton, num, settled, staticServer, waitRun, waitState } from './harness.mjs';
import { exampleProject } from './scratch.mjs';

/** The mdbook binary: on PATH, or where `cargo install` put it (scripts/setup.sh). */
export function mdbookBinary() {
  for (const dir of [...(process.env.PATH ?? '').split(':'), join(homedir(), '.cargo/bin')]) {
    const f = join(dir, 'mdbook');
    if (dir && existsSync(f)) return f;
  }
  throw new Error('mdbook is not installed: run bash scripts/setup.sh (it runs cargo install mdbook --locked)');
}

/** Builds each host in `scratch` and serves its output: `{ name: { url, dir, close } }`. */
export const HOSTS = {
  /** VitePress: server-rendered pages, Vue-bound props, client-side navigation. */
  async vitepress(scratch, tgz) {
    const dir = exampleProject('vitepress-site', scratch, tgz);
    // The repository's VitePress, as `vitepress build` runs it.
    const { build } = await import('vitepress');
    await build(dir);
    const s = await staticServer(join(dir, '.vitepress/dist'));
    return { ...s, dir };
  },
  /** React 19, bundled by Vite. */
  async react(scratch, tgz) {
    const dir = exampleProject('react-page', scratch, tgz);
    await viteBuild({ root: dir, configFile: join(dir, 'vite.config.js'), logLevel: 'warn' });
    const s = await staticServer(join(dir, 'dist'));
    return { ...s, dir };
  },
  /** mdBook: the widgets' files copied into the book's src/, as its README says. */
  async mdbook(scratch, tgz) {
    const dir = exampleProject('mdbook', scratch, tgz);
    cpSync(join(dir, 'node_modules/ekf-slam'), join(dir, 'src/ekf-slam'), { recursive: true });
    execFileSync(mdbookBinary(), ['build', dir], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
    assert.ok(existsSync(join(dir, 'book/ekf-slam/widgets/index.js')), 'mdBook copied the widgets into the book');
    assert.match(readFileSync(join(dir, 'book/loop.html'), 'utf8'), /<ekf-loop-lab seed="3" laps="1"><\/ekf-loop-lab>/);
    const s = await staticServer(join(dir, 'book'));
    return { ...s, dir };
  },
};

/** Steps the stepped lab `tag` past its first lap's end with its +100 button. */
export async function driveLap(page, tag) {
  await waitState(page, tag, ['ready']);
  const lap = await num(page, tag, 'data-steps-per-lap');
  while ((await num(page, tag, 'data-step')) < lap) {
    await clickButton(page, tag, '+100 steps');
    await settled(page, tag);
  }
}

/** The 12-run Monte Carlo of the NEES chart: runs, and its band as the element holds it. */
export async function monteCarlo(page) {
  const tag = 'ekf-nees-chart';
  await waitState(page, tag, ['ready']);
  assert.equal(await page.$eval(tag, (e) => e.runs), 12, 'runs set by the host');
  await clickButton(page, tag, 'Run Monte Carlo');
  await waitRun(page, tag, 'monte-carlo', ['done'], 120000);
  assert.equal(await num(page, tag, 'data-runs'), 12);
  return page.$eval(tag, (e) => e.monteCarloResult[0].band.map((v) => v.toFixed(2)));
}

