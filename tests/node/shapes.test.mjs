// The package's declarations against what it returns: every plain object the classes hand
// out has exactly the keys its `.d.ts` interface declares (optional ones may be absent), the
// filter reads are the same on every class that holds a filter, the lap and box of `world()`
// are the simulator's, the scaling helpers are the meter's own, and no benchmark ships.
import test from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { slam, runs, thrown, repoUrl } from './load.mjs';

const { EkfSlam, LoopLab, NeesLab, ScalingMeter, PoisonedWeb } = slam;
const { UtiasReplay } = runs;
// Both modules' declarations: an interface is looked up in the one that declares it.
const dts = ['pkg/ekf_slam.d.ts', 'pkg/runs/ekf_slam_runs.d.ts'].map((f) => readFileSync(new URL(f, repoUrl), 'utf8')).join('\n');

/** The keys of the object type `name` declares in the .d.ts (`export type name = { … };`, as
 * the generated declarations write it, or `export interface name { … }`): { required: [...],
 * optional: [...] }. */
function declared(name) {
  const at = Math.max(dts.indexOf(`export type ${name} = {`), dts.indexOf(`export interface ${name} `));
  assert.ok(at >= 0, `the .d.ts declares ${name}`);
  const body = dts.slice(dts.indexOf('{', at) + 1);
  const required = [];
  const optional = [];
  let depth = 0;
  for (const line of body.split('\n')) {
    if (depth === 0) {
      const m = line.match(/^\s*(\w+)(\?)?:/);
      if (m) (m[2] ? optional : required).push(m[1]);
      if (/^\s*}/.test(line)) break;
    }
    for (const c of line.replace(/\/\*.*?\*\/|\/\*.*|^\s*\*.*/g, '')) depth += c === '{' ? 1 : c === '}' ? -1 : 0;
  }
  return { required, optional };
}

function assertShape(obj, name) {
  const { required, optional } = declared(name);
  assert.equal(Object.getPrototypeOf(obj), Object.prototype, `${name} is a plain object`);
  const keys = Object.keys(obj);
  for (const k of required) assert.ok(keys.includes(k), `${name}.${k} is declared required but missing`);
  for (const k of keys) assert.ok(required.includes(k) || optional.includes(k), `${name}.${k} is not declared`);
}

test('the interface reader sees required and optional keys', () => {
  const d = declared('Detection');
  assert.deepEqual(d, { required: ['r', 'phi'], optional: ['beacon'] });
  assert.ok(declared('World').required.includes('bounds'));
});

test('every returned object matches its .d.ts interface', () => {
  const loop = new LoopLab({ seed: 2 });
  const ls = loop.step(400);
  assertShape(ls, 'LoopSnapshot');
  ls.detections.forEach((d) => assertShape(d, 'Detection'));
  const world = loop.world();
  assertShape(world, 'World');
  assertShape(world.bounds, 'Bounds');
  loop.free();

  const nees = new NeesLab({ runs: 3, laps: 0.1 });
  assertShape(nees.step(5), 'NeesSnapshot');
  nees.free();

  const meter = new ScalingMeter({ landmarkCounts: [4, 8, 16], updatesPerPoint: 3 });
  let t = 0;
  const clock = () => (t += 1);
  while (meter.step(clock) !== undefined);
  meter.points().forEach((p) => assertShape(p, 'ScalingPoint'));
  assertShape(meter.fit(), 'ScalingFit');
  meter.free();

  const web = new PoisonedWeb({ seed: 4, clutterRate: 1 });
  const ps = web.step(300);
  assertShape(ps, 'PoisonedSnapshot');
  web.landmarks().forEach((l) => assertShape(l, 'LandmarkStatus'));
  assert.ok(web.candidates().length > 0, 'the web has candidates to check');
  web.candidates().forEach((c) => assertShape(c, 'CandidateInfo'));
  web.free();

  const f = new EkfSlam();
  assertShape(f.config(), 'SlamConfig');
  f.observe([{ r: 1, phi: 0.5, id: 0 }]);
  assertShape(f.innovation(0, 1.1, 0.4), 'Innovation');
  f.free();
});

test('UtiasReplay returns the declared UtiasSnapshot and UtiasSummary', () => {
  const bytes = readFileSync(new URL('web/public/data/utias-compact.json', repoUrl));
  const replay = new UtiasReplay(bytes, 'unknown');
  let s = replay.step(0);
  assertShape(s, 'UtiasSnapshot');
  // Step until a frame with readings, and some landmarks.
  while (!replay.done && (s.lastFrame.length === 0 || s.landmarks.length < 3)) s = replay.step(1);
  assertShape(s, 'UtiasSnapshot');
  assert.ok(s.lastFrame.length > 0 && s.landmarks.length >= 3);
  s.landmarks.forEach((l) => {
    assertShape(l, 'UtiasLandmark');
    if (l.identity) assertShape(l.identity, 'UtiasSubject');
  });
  s.lastFrame.forEach((o) => {
    assertShape(o, 'UtiasOutcome');
    assertShape(o.truth, 'UtiasSubject');
  });
  assert.equal(s.eventsDone, replay.eventsDone);
  const sum = replay.summary();
  assertShape(sum, 'UtiasSummary');
  assert.equal(sum.mode, 'unknown');
  replay.free();
});

/** The methods and getters a class's prototype defines (constructor and free aside). */
const members = (cls) =>
  Object.getOwnPropertyNames(cls.prototype).filter((k) => !['constructor', 'free', '__destroy_into_raw'].includes(k) && !k.startsWith('__'));

test('the filter reads are one set on every class that holds a filter, and read that filter', () => {
  const reads = ['mean', 'pose', 'covariance', 'covarianceView', 'poseCovariance', 'landmarkMean', 'landmarkCovariance',
    'crossCovariance', 'correlation', 'landmarkIds', 'indexOf', 'existence', 'candidates', 'nees', 'dim', 'landmarkCount',
    'entriesTouched', 'frame', 'gate', 'newThreshold', 'stateHash', 'innovation'];
  for (const cls of [EkfSlam, LoopLab, NeesLab, ScalingMeter, PoisonedWeb]) {
    const have = members(cls);
    for (const r of reads) assert.ok(have.includes(r), `${cls.name}.${r}`);
  }
  // A lab's reads are its filter's: compare with the standalone copy.
  const web = new PoisonedWeb({ seed: 6, clutterRate: 1 });
  web.step(200);
  const copy = web.filterCopy();
  const truth = Array.from(web.pose()).map((v) => v + 0.01);
  for (const [name, args] of [['mean', []], ['pose', []], ['covariance', []], ['poseCovariance', []], ['landmarkMean', [1]],
    ['landmarkCovariance', [1]], ['crossCovariance', [1]], ['correlation', []], ['landmarkIds', []], ['existence', [1]],
    ['candidates', []], ['nees', [truth]], ['indexOf', [web.landmarkIds()[1]]], ['innovation', [1, 1.2, 0.3]]]) {
    assert.deepEqual(web[name](...args), copy[name](...args), name);
  }
  for (const g of ['dim', 'landmarkCount', 'entriesTouched', 'frame', 'gate', 'newThreshold']) assert.equal(web[g], copy[g], g);
  assert.equal(web.frame, 200);
  assert.match(thrown(() => web.landmarkMean(1000)).message, /landmark index 1000 is out of range/);
  copy.free();
  web.free();
});

test('world(): the lap polyline and the box come from the simulator', () => {
  for (const config of [{}, { straightLengthM: 6, turnRadiusM: 2.5 }]) {
    const lab = new LoopLab(config);
    const w = lab.world();
    const L = w.straightLengthM;
    const r = w.turnRadiusM;
    const path = w.lapPath;
    assert.deepEqual(path[0], [0, 0]);
    assert.deepEqual(path.at(-1), [0, 0]);
    // Every vertex on the stadium: a straight (y = 0 or 2r, 0 ≤ x ≤ L) or a turn (distance r
    // from (0, r) or (L, r), on the outer side).
    let length = 0;
    for (const [x, y] of path) {
      const onStraight = (Math.abs(y) < 1e-12 || Math.abs(y - 2 * r) < 1e-12) && x >= -1e-12 && x <= L + 1e-12;
      const onTurn = (x >= L && Math.abs(Math.hypot(x - L, y - r) - r) < 1e-12) || (x <= 0 && Math.abs(Math.hypot(x, y - r) - r) < 1e-12);
      assert.ok(onStraight || onTurn, `(${x}, ${y}) is off the lap`);
    }
    for (let i = 1; i < path.length; i++) length += Math.hypot(path[i][0] - path[i - 1][0], path[i][1] - path[i - 1][1]);
    assert.ok(length < w.perimeterM && length > 0.999 * w.perimeterM, `polyline ${length} m vs lap ${w.perimeterM} m`);
    // Counter-clockwise: positive signed area.
    let area = 0;
    for (let i = 1; i < path.length; i++) area += path[i - 1][0] * path[i][1] - path[i][0] * path[i - 1][1];
    assert.ok(area > 0);
    // The box holds the lap and the beacons, and each side touches one of them.
    const pts = [...path, ...w.beacons];
    const b = w.bounds;
    assert.equal(b.xmin, Math.min(...pts.map((p) => p[0])));
    assert.equal(b.xmax, Math.max(...pts.map((p) => p[0])));
    assert.equal(b.ymin, Math.min(...pts.map((p) => p[1])));
    assert.equal(b.ymax, Math.max(...pts.map((p) => p[1])));
    lab.free();
  }
});

test('ScalingMeter.predictMs is the fit\'s curve; maxLandmarks is the meter\'s cap', () => {
  const fit = { c0: 0.5, c1: 0.25, c2: 1e-3, exponent: 1.5 };
  for (const n of [0, 1, 10, 123.5, 4000]) assert.equal(ScalingMeter.predictMs(fit, n), 0.5 + 0.25 * n + 1e-3 * n * n);
  // On a real fit: the curve passes near its points (a quadratic fits dim²-cost updates).
  const pts = [10, 20, 40, 80].map((n) => ({ landmarks: n, msPerUpdate: 1e-3 * (3 + 2 * n) ** 2 }));
  const real = ScalingMeter.fitPoints(pts);
  for (const p of pts) assert.ok(Math.abs(ScalingMeter.predictMs(real, p.landmarks) / p.msPerUpdate - 1) < 1e-9);
  assert.match(thrown(() => ScalingMeter.predictMs({ c0: 1, c1: 2 }, 3)).message, /missing field `c2`/);
  assert.match(thrown(() => ScalingMeter.fitPoints([{ landmarks: 3 }])).message, /points\[0\]: missing field `msPerUpdate`/);
  assert.match(thrown(() => ScalingMeter.fitPoints([{ landmarks: 'x', msPerUpdate: 1 }])).message, /points\[0\] field `landmarks`/);

  const max = ScalingMeter.maxLandmarks;
  assert.ok(Number.isInteger(max) && max > 1000);
  new ScalingMeter({ landmarkCounts: [max] }).free();
  assert.match(thrown(() => new ScalingMeter({ landmarkCounts: [max + 1] })).message, new RegExp(`1\\.\\.=${max}, got ${max + 1}`));
  const meter = new ScalingMeter();
  assert.match(thrown(() => meter.measure(max + 1)).message, /landmark/);
  meter.free();
});

test('the package carries no benchmark', () => {
  assert.doesNotMatch(dts, /bench/i, 'the .d.ts names a benchmark');
  const exported = Object.keys(slam);
  assert.deepEqual(exported.filter((k) => /bench|memoryBytes/i.test(k)), []);
  const wasmDts = readFileSync(new URL('pkg/ekf_slam_bg.wasm.d.ts', repoUrl), 'utf8');
  assert.doesNotMatch(wasmDts, /bench/i, 'the wasm exports name a benchmark');
});
