// The npm package as a user gets it: `npm pack` of pkg/, installed offline into a scratch
// project, and the two code samples of its README run there verbatim (the course-page
// sample with a stub `document` and Node's way of handing init() the bytes).
import test from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { repoUrl } from './load.mjs';

const pkgDir = fileURLToPath(new URL('pkg/', repoUrl));
const readme = readFileSync(join(pkgDir, 'README.md'), 'utf8');

/** The fenced code block of `lang` under the heading `heading`. */
function sample(heading, lang) {
  const at = readme.indexOf(`## ${heading}`);
  assert.ok(at >= 0, `README has a "${heading}" section`);
  const m = readme.slice(at).match(new RegExp('```' + lang + '\\n([\\s\\S]*?)```'));
  assert.ok(m, `a ${lang} block under "${heading}"`);
  return m[1];
}

test('npm pack installs offline into a scratch project and the README samples run', (t) => {
  const dir = mkdtempSync(join(tmpdir(), 'ekf-slam-pack-'));
  t.after(() => rmSync(dir, { recursive: true, force: true }));
  const npm = (args, cwd) => execFileSync('npm', args, { cwd, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });

  const packed = JSON.parse(npm(['pack', pkgDir, '--json', '--pack-destination', dir], dir));
  const files = packed[0].files.map((f) => f.path).sort();
  // The main module's files, the runs module's under runs/, and the widgets under widgets/
  // (tests/browser/package.test.mjs drives them).
  assert.deepEqual(
    files.filter((f) => !f.startsWith('widgets/')),
    ['README.md', 'custom-elements.json', 'ekf_slam.d.ts', 'ekf_slam.js', 'ekf_slam_bg.wasm', 'package.json', 'runs/ekf_slam_runs.d.ts', 'runs/ekf_slam_runs.js', 'runs/ekf_slam_runs_bg.wasm'],
  );
  assert.ok(files.includes('widgets/index.js'), files.join(', '));
  const tgz = join(dir, packed[0].filename);

  const project = join(dir, 'course');
  execFileSync('mkdir', ['-p', project]);
  writeFileSync(join(project, 'package.json'), JSON.stringify({ name: 'course', private: true, type: 'module' }));
  npm(['install', '--offline', '--no-audit', '--no-fund', tgz], project);
  const installed = JSON.parse(readFileSync(join(project, 'node_modules/ekf-slam/package.json'), 'utf8'));
  assert.equal(installed.name, 'ekf-slam');
  assert.equal(installed.license, 'MIT');
  assert.ok(existsSync(join(project, 'node_modules/ekf-slam/ekf_slam_bg.wasm')));

  // Every entry of the package imports in Node, as a server-rendering site generator
  // (VitePress, Astro, Next.js) imports it: the widgets' modules too, which define
  // nothing there and touch no browser global at load.
  const entries = Object.entries(installed.exports)
    .filter(([, v]) => typeof v === 'object' && v.default?.endsWith('.js'))
    .map(([k]) => `ekf-slam${k.slice(1)}`);
  assert.ok(entries.includes('ekf-slam/widgets') && entries.includes('ekf-slam/widgets/loop-lab') && entries.length >= 9, entries.join(', '));
  for (const entry of entries) {
    const probe = `await import(${JSON.stringify(entry)});
for (const g of ['window', 'document', 'HTMLElement', 'customElements']) if (g in globalThis) throw new Error(\`importing ${entry} defined \${g}\`);`;
    execFileSync('node', ['--input-type=module', '-e', probe], { cwd: project, encoding: 'utf8' });
  }
  assert.equal(installed.customElements, 'custom-elements.json');
  const cem = JSON.parse(readFileSync(join(project, 'node_modules/ekf-slam/custom-elements.json'), 'utf8'));
  assert.equal(cem.schemaVersion, '2.1.0');

  // The repository README's JavaScript quick start, verbatim: the worked example, then
  // exercise 4's lesson on one lap (the diagonal-only filter's error far above its claim).
  const top = readFileSync(new URL('README.md', repoUrl), 'utf8');
  const quick = top.slice(top.indexOf('## JavaScript quick start')).match(/```js\n([\s\S]*?)```/)[1];
  writeFileSync(join(project, 'quick.mjs'), quick);
  const [worked, honest, ablated] = execFileSync('node', ['quick.mjs'], { cwd: project, encoding: 'utf8' }).trim().split('\n');
  assert.equal(worked, '[0.005,0,0,0.005]');
  const ratio = (line, name) => {
    assert.ok(line.startsWith(`${name} `), line);
    return Number(line.slice(name.length + 1));
  };
  assert.ok(ratio(ablated, 'diagonal only') > 5 * ratio(honest, 'honest'), `${honest}; ${ablated}`);

  // "In Node": verbatim.
  writeFileSync(join(project, 'node.mjs'), sample('In Node', 'js'));
  const out = execFileSync('node', ['node.mjs'], { cwd: project, encoding: 'utf8' });
  const sjj = JSON.parse(out.trim());
  assert.equal(sjj.length, 4);
  [0.005, 0, 0, 0.005].forEach((want, k) => assert.ok(Math.abs(sjj[k] - want) < 1e-15, `Σjj = ${out}`));

  // The README's alternative for older Node: a path relative to a script in the project root.
  const alt = sample('In Node', 'js').replace(
    "new URL(import.meta.resolve('ekf-slam/ekf_slam_bg.wasm'))",
    "new URL('./node_modules/ekf-slam/ekf_slam_bg.wasm', import.meta.url)",
  );
  assert.ok(readme.includes("readFileSync(new URL('./node_modules/ekf-slam/ekf_slam_bg.wasm', import.meta.url))"));
  assert.notEqual(alt, sample('In Node', 'js'));
  writeFileSync(join(project, 'alt.mjs'), alt);
  assert.equal(execFileSync('node', ['alt.mjs'], { cwd: project, encoding: 'utf8' }), out);

  // "The long runs": the runs module from its own export, its binary from the package.
  writeFileSync(join(project, 'runs.mjs'), sample('The long runs', 'js'));
  const gates = JSON.parse(execFileSync('node', ['runs.mjs'], { cwd: project, encoding: 'utf8' }).trim());
  assert.deepEqual(gates.map((g) => g[0]), [3, 20]);
  for (const [, duplicates, wrong] of gates) assert.ok(Number.isFinite(duplicates) && Number.isFinite(wrong), JSON.stringify(gates));

  // "On a course page": the module script, with Node's init and a stub document.
  const html = sample('On a course page', 'html');
  const script = html.replace(/^<script type="module">\n/, '').replace(/<\/script>\n?$/, '');
  assert.ok(script.includes('await init();'));
  const page = script
    .replace("'./node_modules/ekf-slam/ekf_slam.js'", "'ekf-slam'")
    .replace(
      'await init();',
      "await init({ module_or_path: (await import('node:fs')).readFileSync(new URL(import.meta.resolve('ekf-slam/ekf_slam_bg.wasm'))) });",
    );
  writeFileSync(
    join(project, 'page.mjs'),
    'globalThis.document = { body: {} };\n' + page + '\nconsole.log(document.body.textContent);\n',
  );
  const lines = execFileSync('node', ['page.mjs'], { cwd: project, encoding: 'utf8' }).trim().split('\n');
  assert.match(lines.at(-1), /^3 landmarks, σx = \d\.\d{3} m$/);
  const births = lines.filter((l) => l.startsWith('landmark '));
  assert.equal(births.length, 3, lines.join('\n'));
});

test('the package.json fields and the README are ours', () => {
  const pkg = JSON.parse(readFileSync(join(pkgDir, 'package.json'), 'utf8'));
  const template = JSON.parse(readFileSync(new URL('pkg-template/package.json', repoUrl), 'utf8'));
  for (const k of ['name', 'description', 'license', 'repository', 'keywords', 'exports']) {
    assert.deepEqual(pkg[k], template[k], k);
  }
  assert.equal(pkg.type, 'module');
  assert.equal(readme, readFileSync(new URL('pkg-template/README.md', repoUrl), 'utf8'));
});
