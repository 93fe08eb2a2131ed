// The package's TypeScript declarations: the documented defaults are the real ones, and a
// course page written in strict TypeScript type-checks against them (and misuse does not).
import test from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync, rmSync, existsSync, symlinkSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { slam, repoUrl } from './load.mjs';

const pkgDir = fileURLToPath(new URL('pkg/', repoUrl));
const dts = readFileSync(join(pkgDir, 'ekf_slam.d.ts'), 'utf8');

test('every SlamConfig field documents its @default, and it is the default', () => {
  // The declaration is generated from the Rust type (ts-rs): `export type SlamConfig = { … };`,
  // each field's doc comment, `@default` its last line, above the field.
  const body = dts.slice(dts.indexOf('export type SlamConfig = {'));
  const block = body.slice(0, body.indexOf('};'));
  const documented = {};
  for (const m of block.matchAll(/@default (.+?)\s*\n\s*\*\/\s*\n\s*(\w+)\?:/g)) {
    documented[m[2]] = new Function(`return (${m[1]});`)();
  }
  const f = new slam.EkfSlam();
  const actual = f.config();
  f.free();
  assert.deepEqual(Object.keys(documented).sort(), Object.keys(actual).sort(), 'one @default per config field');
  for (const [k, want] of Object.entries(documented)) {
    const got = actual[k];
    if (typeof want === 'number') assert.ok(Math.abs(got - want) <= 1e-15 * Math.abs(want), `${k}: ${got} vs ${want}`);
    else if (Array.isArray(want)) want.forEach((w, i) => assert.ok(Math.abs(got[i] - w) <= 1e-15 * Math.abs(w), `${k}[${i}]`));
    else assert.equal(got, want, k);
  }
});

const tsc = fileURLToPath(new URL('node_modules/.bin/tsc', repoUrl));

test('a strict TypeScript page type-checks against ekf_slam.d.ts', { skip: !existsSync(tsc) && 'no tsc' }, (t) => {
  const dir = mkdtempSync(join(tmpdir(), 'ekf-slam-ts-'));
  t.after(() => rmSync(dir, { recursive: true, force: true }));
  symlinkSync(pkgDir, join(dir, 'pkg'));
  writeFileSync(
    join(dir, 'page.ts'),
    `import init, { EkfSlam, LoopLab, NeesLab, ScalingMeter, type SlamEvent, type SlamConfig, type Bounds } from './pkg/ekf_slam.js';
import initRuns, { UtiasReplay, type UtiasSnapshot } from './pkg/runs/ekf_slam_runs.js';
await init();
await initRuns();
const config: SlamConfig = { sigmaR: 0.1, metric: 'mahalanobis', initialPose: [0, 0, 0] };
const f = new EkfSlam(config);
f.predict(0.5, 0.1, 0.1);
const events: SlamEvent[] = f.observe([{ r: 1, phi: 0 }, { r: 2, phi: 1, id: 3 }]);
for (const e of events) {
  if (e.kind === 'matched') { const n: number = e.nis + e.landmark; void n; }
  if (e.kind === 'candidate') { const c: number = e.candidate; void c; }
}
const p: Float64Array = f.covariance();
const n: number = f.dim * f.landmarkCount + f.entriesTouched + p[0];
const back: EkfSlam = EkfSlam.importState(f.exportState());
const lab = new LoopLab({ seed: 3, diagonalOnly: true });
const s = lab.step(10);
const x: number = s.truePose[0] + s.poseCovariance[4] + s.events.length + n;
const nees = new NeesLab({ runs: 4 });
const progress: number = nees.advance(100);
const w = lab.world();
const lap: [number, number][] = w.lapPath;
const box: Bounds = w.bounds;
const fit = new ScalingMeter().fit();
const ms: number = fit ? ScalingMeter.predictMs(fit, 100) : ScalingMeter.maxLandmarks;
const replay = new UtiasReplay(new Uint8Array(), 'known');
const snap: UtiasSnapshot = replay.step(1);
const est: number = snap.estimatedPose[0] + snap.landmarks.length + replay.summary().poseRmseM;
for (const o of snap.lastFrame) if (o.event.kind === 'matched') void (o.event.nis + o.truth.subject);
// @ts-expect-error: a snapshot has no such key (step returns a typed object, not any)
void replay.step(1).estimate;
// @ts-expect-error: the static cap is read-only
ScalingMeter.maxLandmarks = 5;
const inn = f.innovation(0, 1, 0.2);
const innovationSum: number = inn.nu[1] + inn.s[3] + inn.nis;
void lap; void box; void ms; void est; void innovationSum;
// @ts-expect-error: an unknown config field
new EkfSlam({ sigma_r: 0.1 });
// @ts-expect-error: a metric that does not exist
new EkfSlam({ metric: 'euclidean' });
// @ts-expect-error: a feature needs phi
f.observe([{ r: 1 }]);
for (const e of events) {
  // @ts-expect-error: a born event has no nis
  if (e.kind === 'born') void e.nis;
}
void x; void back; void progress;
`,
  );
  try {
    execFileSync(
      tsc,
      ['--noEmit', '--strict', '--target', 'es2022', '--module', 'es2022', '--moduleResolution', 'bundler', '--lib', 'es2022,dom,esnext.disposable', 'page.ts'],
      { cwd: dir, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] },
    );
  } catch (e) {
    assert.fail(`tsc: ${e.stdout}${e.stderr}`);
  }
});

test('the package README\'s samples type-check, strictly, against the generated declarations', { skip: !existsSync(tsc) && 'no tsc' }, (t) => {
  const readme = readFileSync(new URL('pkg-template/README.md', repoUrl), 'utf8');
  // Every fenced js block, and the module script of every html block, in order.
  // A block that imports another package than this one (a host's configuration, such as
  // VitePress's theme file) is that host's code, typed by the host's own declarations.
  const ours = (body) => [...body.matchAll(/\bfrom\s+'([^']+)'|\bimport\s+'([^']+)'/g)].every(([, a, b]) => /^(ekf-slam|\.|node:)/.test(a ?? b));
  const blocks = [...readme.matchAll(/```(js|html)\n([\s\S]*?)```/g)]
    .flatMap(([, lang, body]) => (lang === 'js' ? [body] : [...body.matchAll(/<script type="module">([\s\S]*?)<\/script>/g)].map((m) => m[1])))
    .filter(ours);
  assert.ok(blocks.length >= 4, `${blocks.length} samples`);
  const dir = mkdtempSync(join(tmpdir(), 'ekf-slam-readme-ts-'));
  t.after(() => rmSync(dir, { recursive: true, force: true }));
  symlinkSync(pkgDir, join(dir, 'pkg'));
  // What the samples take from Node, declared as narrowly as they use it (no @types/node here).
  writeFileSync(join(dir, 'node.d.ts'), "declare module 'node:fs' { export function readFileSync(path: URL | string): Uint8Array; }\n");
  const files = blocks.map((body, i) => {
    const file = `sample${i}.ts`;
    // The package as the samples name it, resolved to the built pkg/.
    let text = body
      .replaceAll("'./node_modules/ekf-slam/ekf_slam.js'", "'./pkg/ekf_slam.js'")
      .replaceAll("from 'ekf-slam/runs'", "from './pkg/runs/ekf_slam_runs.js'")
      .replaceAll("from 'ekf-slam'", "from './pkg/ekf_slam.js'")
      .replaceAll("import 'ekf-slam/widgets';", '');
    // A sample that only shows a call (the JCBB one-liner) uses the class of the sample before it.
    if (!/\bimport\b/.test(text) && /\bEkfSlam\b/.test(text)) text = `import { EkfSlam } from './pkg/ekf_slam.js';\n${text}`;
    writeFileSync(join(dir, file), `${text}\nexport {};\n`);
    return file;
  });
  try {
    execFileSync(
      tsc,
      ['--noEmit', '--strict', '--target', 'es2022', '--module', 'es2022', '--moduleResolution', 'bundler', '--lib', 'es2022,dom,esnext.disposable', 'node.d.ts', ...files],
      { cwd: dir, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] },
    );
  } catch (e) {
    assert.fail(`tsc: ${e.stdout}${e.stderr}`);
  }
});
