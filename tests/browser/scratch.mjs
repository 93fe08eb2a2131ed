// The package as a course author installs it: `npm pack` of pkg/ into a scratch folder
// under test-output/ (never elsewhere), and projects there with the tarball installed
// offline (it has no dependencies). A project's other tools (Vite, VitePress, React) are
// the repository's own: the scratch folder sits inside the checkout, so Node finds them
// in its node_modules/.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { cpSync, existsSync, mkdirSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { outDir, root } from './harness.mjs';

export const pkgDir = `${root}pkg`;

const npmEnv = {
  ...process.env,
  npm_config_cache: `${outDir}/npm-cache`,
  npm_config_update_notifier: 'false',
  npm_config_fund: 'false',
  npm_config_audit: 'false',
};

export const npm = (args, cwd) => execFileSync('npm', args, { cwd, env: npmEnv, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });

/** A fresh scratch folder with the packed package in it: `{ scratch, tgz, packed }`
 * (`packed` is `npm pack --json`'s entry). */
export function packPackage(prefix) {
  assert.ok(existsSync(`${pkgDir}/widgets/index.js`), 'pkg/widgets is missing: run bash scripts/build-pkg.sh');
  mkdirSync(`${outDir}/tmp`, { recursive: true });
  const scratch = mkdtempSync(join(`${outDir}/tmp`, prefix));
  const packed = JSON.parse(npm(['pack', pkgDir, '--json', '--pack-destination', scratch], scratch))[0];
  return { scratch, tgz: join(scratch, packed.filename), packed };
}

/** A copy of `examples/<name>` in `scratch` with the tarball installed. The example's
 * package.json must list ekf-slam; its other dependencies (the host's own tools) are
 * dropped, as the repository provides them. */
export function exampleProject(name, scratch, tgz) {
  const dir = join(scratch, name);
  cpSync(`${root}examples/${name}`, dir, {
    recursive: true,
    filter: (f) => !/node_modules|[/\\]dist$|[/\\]book$|[/\\]cache$|src[/\\]ekf-slam/.test(f),
  });
  const pkgFile = join(dir, 'package.json');
  const pkg = existsSync(pkgFile) ? JSON.parse(readFileSync(pkgFile, 'utf8')) : { name, private: true };
  if (existsSync(pkgFile)) assert.ok(pkg.dependencies?.['ekf-slam'], `examples/${name} depends on ekf-slam`);
  delete pkg.devDependencies;
  pkg.dependencies = {};
  writeFileSync(pkgFile, JSON.stringify(pkg, null, 2));
  npm(['install', '--offline', tgz], dir);
  return dir;
}
