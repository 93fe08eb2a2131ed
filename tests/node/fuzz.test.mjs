// A seeded fuzz of the package's EkfSlam, as a hostile page would drive it: random configs,
// random sequences of predict, observe (known and bare features), retireLandmark,
// cutCorrelations, reads, clone and exportState/importState, with about 8 % of the arguments
// replaced by NaN, ±Infinity, ±1e308, 5e-324, ±2⁵³ or a value of the wrong type, and
// exported JSON corrupted (a number changed, an array shortened or doubled, a field removed,
// the text truncated). Asserted after every call:
//   - no trap: a wasm RuntimeError would stop every widget on the page;
//   - a call that throws throws an Error with a message, and changes nothing (stateHash and
//     exportState identical before and after);
//   - after a call that succeeds — and for every corrupted snapshot importState accepts —
//     Σ passes checkCovariance() and an independent oracle written here (an LDLᵀ of the
//     correlation matrix plus the tolerance, dense, in JS, on a copy of covarianceView());
//   - wasm memory stays below MEMORY_BOUND.
// It prints the seed, how to rerun, and the counts of calls and refusals by kind.
//
//   FUZZ_SEED=7 node --test tests/node/fuzz.test.mjs        another seed
//   FUZZ_CALLS=100000 node --test tests/node/fuzz.test.mjs  a longer run
import test from 'node:test';
import assert from 'node:assert/strict';
import { slam, wasm } from './load.mjs';

const { EkfSlam } = slam;

const SEED = Number(process.env.FUZZ_SEED ?? 20260113);
const CALLS = Number(process.env.FUZZ_CALLS ?? 24000);
/** No run may grow wasm memory past this: the maps stay below 40 landmarks (Σ < 30 kB), so
 *  anything near it would be an allocation proportional to a snapshot's claim. */
const MEMORY_BOUND = 32 * 2 ** 20;

/** sfc32: a small seeded generator, uniform on [0, 1). */
function generator(seed) {
  let a = 0x9e3779b9, b = 0x243f6a88, c = 0xb7e15162, d = seed >>> 0;
  const next = () => {
    a >>>= 0; b >>>= 0; c >>>= 0; d >>>= 0;
    const t = (a + b + d) >>> 0;
    d = (d + 1) >>> 0;
    a = b ^ (b >>> 9);
    b = (c + (c << 3)) >>> 0;
    c = ((c << 21) | (c >>> 11)) >>> 0;
    c = (c + t) >>> 0;
    return t / 4294967296;
  };
  for (let i = 0; i < 16; i++) next();
  const rng = {
    u: next,
    range: (lo, hi) => lo + (hi - lo) * next(),
    int: (n) => Math.floor(next() * n),
    pick: (xs) => xs[Math.floor(next() * xs.length)],
    gauss: () => Math.sqrt(-2 * Math.log(1 - next())) * Math.cos(2 * Math.PI * next()),
  };
  return rng;
}

const ABSURD_NUMBERS = [NaN, Infinity, -Infinity, 1e308, -1e308, 5e-324, 2 ** 53, -(2 ** 53), 0];
const WRONG_TYPES = ['0.1', 'abc', null, undefined, {}, [1, 2], true, 10n];

/** `plausible`, or in 8 % of the calls an absurd number or a value of the wrong type. */
function arg(rng, plausible) {
  if (rng.u() >= 0.08) return plausible;
  return rng.u() < 0.7 ? rng.pick(ABSURD_NUMBERS) : rng.pick(WRONG_TYPES);
}

function randomConfig(rng) {
  const logU = (lo, hi) => 10 ** rng.range(lo, hi);
  const c = {
    alongTrack: arg(rng, rng.u() < 0.1 ? 0 : logU(-4, 0)),
    crossTrack: arg(rng, rng.u() < 0.1 ? 0 : logU(-4, 0)),
    headingPerMetre: arg(rng, rng.u() < 0.1 ? 0 : logU(-4, 0)),
    headingPerRadian: arg(rng, rng.u() < 0.1 ? 0 : logU(-4, 0)),
    sigmaR: arg(rng, logU(-3, 0)),
    sigmaPhi: arg(rng, logU(-3.5, -0.5)),
    maxRange: arg(rng, rng.range(1, 12)),
    fieldOfView: arg(rng, rng.range(1, 2 * Math.PI)),
    gateProbability: arg(rng, rng.range(0.9, 0.995)),
    metric: rng.pick(['likelihood', 'mahalanobis']),
    provisional: rng.u() < 0.7,
    promoteAfter: 1 + rng.int(4),
    candidateWindow: 1 + rng.int(12),
    initialPose: [arg(rng, rng.range(-2, 2)), 0, arg(rng, rng.range(-3, 3))],
    maxLandmarks: arg(rng, 2 + rng.int(30)),
    linearization: rng.pick(['standard', 'firstEstimates', 'rightInvariant']),
    updateMode: rng.pick(['sequential', 'joint']),
  };
  const v = [logU(-6, 0), logU(-6, 0), arg(rng, logU(-8, -1))];
  c.initialCovariance = rng.u() < 0.2 ? [0, 0, 0, 0, 0, 0, 0, 0, 0] : [v[0], 0, 0, 0, v[1], 0, 0, 0, v[2]];
  if (rng.u() < 0.1) c.maxSpeed = arg(rng, 50);
  if (rng.u() < 0.1) c.maxTurnRate = arg(rng, 50);
  if (rng.u() < 0.1) c.maxDt = arg(rng, 10);
  if (rng.u() < 0.03) c.sigma_r = 0.1; // an unknown key
  return c;
}

// ------------------------------------------------------------------------ the oracle

const TOLERANCE = 1e-9;

/** Is the packed lower triangle `p` (dimension n) a covariance within TOLERANCE? Checked
 *  here, independently of the package: finite, variances ≥ 0, zero-variance rows zero, and an
 *  LDLᵀ factorization of the dense correlation matrix R + τI with every pivot > 0.
 *  Returns null, or what is wrong. */
function oracle(p, n) {
  const at = (i, j) => (i >= j ? p[(i * (i + 1)) / 2 + j] : p[(j * (j + 1)) / 2 + i]);
  if (p.length !== (n * (n + 1)) / 2) return `length ${p.length} for dimension ${n}`;
  for (const v of p) if (!Number.isFinite(v)) return `a non-finite entry ${v}`;
  const d = Array.from({ length: n }, (_, i) => at(i, i));
  const live = [];
  for (let i = 0; i < n; i++) {
    if (d[i] < 0) return `variance ${i} is ${d[i]}`;
    if (d[i] === 0) {
      for (let j = 0; j < n; j++) if (at(i, j) !== 0) return `row ${i} has no variance but covaries with ${j}`;
    } else live.push(i);
  }
  const m = live.length;
  const a = new Float64Array(m * m);
  for (let r = 0; r < m; r++) {
    for (let c = 0; c < m; c++) {
      const [i, j] = [live[r], live[c]];
      a[r * m + c] = r === c ? 1 + TOLERANCE : at(i, j) / (Math.sqrt(d[i]) * Math.sqrt(d[j]));
    }
  }
  // LDLᵀ, column by column: L unit lower triangular (below the diagonal of `a`), D on it.
  for (let k = 0; k < m; k++) {
    let dk = a[k * m + k];
    for (let s = 0; s < k; s++) dk -= a[k * m + s] * a[k * m + s] * a[s * m + s];
    if (!(dk > 0)) return `LDLᵀ pivot ${k} of R + τI is ${dk}`;
    a[k * m + k] = dk;
    for (let i = k + 1; i < m; i++) {
      let v = a[i * m + k];
      for (let s = 0; s < k; s++) v -= a[i * m + s] * a[k * m + s] * a[s * m + s];
      a[i * m + k] = v / dk;
    }
  }
  return null;
}

function packed(f) {
  return Float64Array.from(f.covarianceView());
}

// ------------------------------------------------------------------------ corruption

/** One corruption of an exported snapshot's text. */
function corrupt(rng, json) {
  const kind = rng.int(5);
  if (kind === 0) return { kind: 'truncated text', text: json.slice(0, rng.int(json.length)) };
  const state = JSON.parse(json);
  const arrays = [];
  const walk = (v, path) => {
    if (Array.isArray(v)) {
      if (v.every((x) => typeof x === 'number')) arrays.push([v, path]);
      else v.forEach((x, i) => walk(x, `${path}[${i}]`));
    } else if (v && typeof v === 'object') for (const [k, x] of Object.entries(v)) walk(x, `${path}.${k}`);
  };
  walk(state, '');
  if (kind === 1) {
    // A field removed, at the top level or in the config.
    const inner = rng.u() < 0.5 ? state : state.config;
    const keys = Object.keys(inner);
    delete inner[rng.pick(keys)];
    return { kind: 'field removed', text: JSON.stringify(state) };
  }
  if (kind === 2 || arrays.length === 0) {
    // A number changed: in an array, or a scalar of the state or its config.
    if (arrays.length > 0 && rng.u() < 0.7) {
      const [a] = rng.pick(arrays);
      if (a.length > 0) {
        const i = rng.int(a.length);
        const old = a[i];
        a[i] = rng.pick([-old - 1e-3, old * (1 + rng.range(-0.5, 0.5)), old + rng.range(-1, 1), rng.range(-1e3, 1e3), 2 ** 53]);
      }
    } else {
      const inner = rng.u() < 0.5 ? state : state.config;
      const numeric = Object.keys(inner).filter((k) => typeof inner[k] === 'number');
      if (numeric.length > 0) {
        const k = rng.pick(numeric);
        inner[k] = rng.pick([inner[k] + 1, -inner[k], inner[k] * 1e6, 4294967295, 2 ** 32, 1e300]);
      }
    }
    return { kind: 'number changed', text: JSON.stringify(state) };
  }
  const [a] = rng.pick(arrays);
  if (kind === 3) {
    a.length = rng.int(a.length);
    return { kind: 'array shortened', text: JSON.stringify(state) };
  }
  a.push(...a.slice());
  return { kind: 'array doubled', text: JSON.stringify(state) };
}

// ------------------------------------------------------------------------ the run

function fuzz(seed, calls) {
  const rng = generator(seed);
  const counts = {};
  const refused = {};
  let worstPivotFailures = 0;
  let brokenImports = 0;
  let acceptedCorrupted = 0;
  let maxMemory = wasm.memory.buffer.byteLength;
  const count = (kind, ok) => {
    counts[kind] = (counts[kind] ?? 0) + 1;
    if (!ok) refused[kind] = (refused[kind] ?? 0) + 1;
  };
  const where = (i, what) => `seed ${seed}, call ${i} (${what})`;
  /** Runs `fn`; returns [ok, value]. A trap or a non-Error throw fails the test at once. */
  const attempt = (i, what, fn) => {
    try {
      return [true, fn()];
    } catch (e) {
      assert.ok(!(e instanceof WebAssembly.RuntimeError), `${where(i, what)}: a wasm trap: ${e}`);
      assert.ok(e instanceof Error, `${where(i, what)}: threw a non-Error: ${e}`);
      assert.ok(typeof e.message === 'string' && e.message.length > 0, `${where(i, what)}: an Error without a message`);
      return [false, e];
    }
  };
  const invariant = (f, i, what) => {
    assert.ok(f.landmarkCount <= f.config().maxLandmarks, `${where(i, what)}: ${f.landmarkCount} landmarks in a map of at most ${f.config().maxLandmarks}`);
    const c = f.checkCovariance();
    const o = oracle(packed(f), f.dim);
    assert.ok(c.ok, `${where(i, what)}: checkCovariance refused Σ: ${c.message}`);
    assert.equal(c.tolerance, TOLERANCE);
    if (o !== null) worstPivotFailures++;
    assert.equal(o, null, `${where(i, what)}: the oracle refused Σ: ${o}`);
  };

  const newFilter = (i) => {
    for (;;) {
      const config = rng.u() < 0.1 ? undefined : randomConfig(rng);
      const [ok, f] = attempt(i, 'new EkfSlam', () => new EkfSlam(config));
      count('new', ok);
      if (ok) {
        invariant(f, i, 'new EkfSlam');
        return f;
      }
    }
  };

  let f = newFilter(0);
  const beacons = Array.from({ length: 12 }, () => [rng.range(-6, 6), rng.range(-6, 6)]);
  let truth = [0, 0, 0];
  for (let i = 0; i < calls; i++) {
    const roll = rng.u();
    /** A mutating call on `f`: refused → nothing changed; accepted → the invariant holds. */
    const mutate = (kind, fn) => {
      const hash = f.stateHash();
      const json = f.exportState();
      const [ok, value] = attempt(i, kind, fn);
      count(kind, ok);
      if (ok) invariant(f, i, kind);
      else {
        assert.equal(f.stateHash(), hash, `${where(i, kind)}: a refused call changed the state hash (${value.message})`);
        assert.equal(f.exportState(), json, `${where(i, kind)}: a refused call changed the snapshot (${value.message})`);
      }
      return ok;
    };
    if (roll < 0.004) {
      f.free();
      f = newFilter(i);
      truth = [0, 0, 0];
    } else if (roll < 0.33) {
      const wild = rng.u() < 0.1;
      const dt = arg(rng, wild ? rng.range(0.1, 10) : rng.range(1e-3, 0.3));
      const v = arg(rng, wild ? rng.range(-50, 50) : rng.range(-0.3, 1.2));
      const w = arg(rng, wild ? rng.range(-50, 50) : rng.range(-1.5, 1.5));
      if (mutate('predict', () => f.predict(v, w, dt)) && [v, w, dt].every((x) => typeof x === 'number')) {
        const half = (w * dt) / 2;
        const chord = Math.abs(half) < 1e-9 ? v * dt : (v * dt * Math.sin(half)) / half;
        truth = [truth[0] + chord * Math.cos(truth[2] + half), truth[1] + chord * Math.sin(truth[2] + half), truth[2] + w * dt];
        if (!truth.every(Number.isFinite) || Math.hypot(truth[0], truth[1]) > 20) truth = [0, 0, 0];
      }
    } else if (roll < 0.75) {
      const bare = roll >= 0.55;
      const features = [];
      for (const [id, [bx, by]] of beacons.entries()) {
        const r = Math.hypot(bx - truth[0], by - truth[1]);
        if (r > 8 || rng.u() < 0.3) continue;
        const feature = {
          r: Math.max(0.01, r + 0.05 * rng.gauss()),
          phi: Math.atan2(by - truth[1], bx - truth[0]) - truth[2] + 0.03 * rng.gauss(),
        };
        if (!bare) feature.id = rng.u() < 0.05 ? rng.int(100) : id;
        features.push(feature);
      }
      if (rng.u() < 0.3) features.push({ r: rng.range(0.1, 6), phi: rng.range(-Math.PI, Math.PI) });
      // The frame is one argument: in 8 % of the calls one of its values is absurd or mistyped,
      // or the frame itself is not an array of features.
      let frame = features;
      if (rng.u() < 0.08) {
        if (features.length > 0 && rng.u() < 0.8) {
          const k = rng.pick(['r', 'phi', 'id', 'extra']);
          features[rng.int(features.length)][k] = rng.u() < 0.7 ? rng.pick(ABSURD_NUMBERS) : rng.pick(WRONG_TYPES);
        } else frame = rng.pick(WRONG_TYPES);
      }
      mutate(bare ? 'observe (bare)' : 'observe (known)', () => f.observe(frame));
    } else if (roll < 0.79) {
      const ids = f.landmarkIds();
      const id = ids.length > 0 && rng.u() < 0.8 ? ids[rng.int(ids.length)] : arg(rng, rng.int(1000));
      mutate('retireLandmark', () => f.retireLandmark(id));
    } else if (roll < 0.8) {
      mutate('cutCorrelations', () => f.cutCorrelations());
    } else if (roll < 0.88) {
      const hash = f.stateHash();
      const n = f.landmarkCount;
      const j = n > 0 && rng.u() < 0.8 ? rng.int(n) : arg(rng, rng.int(1000));
      const reads = [
        () => f.mean(), () => f.covariance(), () => f.correlation(), () => f.poseCovariance(),
        () => f.landmarkMean(j), () => f.landmarkCovariance(j), () => f.crossCovariance(j), () => f.existence(j),
        () => f.innovation(j, arg(rng, rng.range(0.1, 5)), arg(rng, 0.3)),
        () => f.nees([arg(rng, 0.1), 0, arg(rng, 0.2)]), () => f.candidates(), () => f.landmarkIds(),
        () => f.indexOf(arg(rng, rng.int(50))), () => f.config(), () => f.dim + f.frame + f.entriesTouched + f.gate,
      ];
      const [ok] = attempt(i, 'reads', rng.pick(reads));
      count('reads', ok);
      assert.equal(f.stateHash(), hash, `${where(i, 'reads')}: a read changed the state`);
    } else if (roll < 0.9) {
      const g = f.clone();
      count('clone', true);
      assert.equal(g.stateHash(), f.stateHash());
      assert.equal(g.exportState(), f.exportState());
      invariant(g, i, 'clone');
      if (rng.u() < 0.5) {
        f.free();
        f = g;
      } else g.free();
    } else if (roll < 0.94) {
      const json = f.exportState();
      const [ok, g] = attempt(i, 'importState', () => EkfSlam.importState(json));
      count('exportState/importState', ok);
      assert.ok(ok, `${where(i, 'importState')}: the filter's own snapshot was refused: ${g?.message}`);
      assert.equal(g.exportState(), json);
      assert.equal(g.stateHash(), f.stateHash());
      g.free();
    } else {
      const { kind, text } = corrupt(rng, f.exportState());
      const [ok, g] = attempt(i, `importState (${kind})`, () => EkfSlam.importState(text));
      count('importState (corrupted)', ok);
      count(`  corrupted: ${kind}`, ok);
      if (ok) {
        acceptedCorrupted++;
        const c = g.checkCovariance();
        if (!c.ok || oracle(packed(g), g.dim) !== null) brokenImports++;
        invariant(g, i, `an accepted snapshot (${kind})`);
        if (rng.u() < 0.3) {
          f.free();
          f = g;
        } else g.free();
      }
    }
    maxMemory = Math.max(maxMemory, wasm.memory.buffer.byteLength);
    assert.ok(maxMemory < MEMORY_BOUND, `${where(i, 'memory')}: wasm memory grew to ${maxMemory} bytes`);
  }
  f.free();
  return { counts, refused, worstPivotFailures, brokenImports, acceptedCorrupted, maxMemory };
}

test(`fuzz of the package API (seed ${SEED}, ${CALLS} calls)`, () => {
  console.log(`fuzz: seed ${SEED}, ${CALLS} calls; rerun with FUZZ_SEED=${SEED} node --test tests/node/fuzz.test.mjs (FUZZ_SEED=<n> for another seed, FUZZ_CALLS=<n> for more calls)`);
  const t0 = performance.now();
  const r = fuzz(SEED, CALLS);
  const total = Object.entries(r.counts).filter(([k]) => !k.startsWith(' ')).reduce((s, [, v]) => s + v, 0);
  const refusedTotal = Object.entries(r.refused).filter(([k]) => !k.startsWith(' ')).reduce((s, [, v]) => s + v, 0);
  console.log(`fuzz: ${total} calls, ${refusedTotal} refused, in ${((performance.now() - t0) / 1000).toFixed(1)} s; wasm memory at most ${(r.maxMemory / 2 ** 20).toFixed(1)} MiB`);
  for (const [k, v] of Object.entries(r.counts).sort()) console.log(`fuzz:   ${k}: ${v} calls, ${r.refused[k] ?? 0} refused`);
  console.log(`fuzz: corrupted snapshots accepted: ${r.acceptedCorrupted}, of which with a broken Σ: ${r.brokenImports}; filters left non-PSD: ${r.worstPivotFailures}`);
  assert.ok(total >= 20000, `only ${total} calls`);
  assert.equal(r.brokenImports, 0);
  assert.equal(r.worstPivotFailures, 0);
  // The fuzz exercised what it claims: every kind of call, accepted and refused.
  for (const kind of ['predict', 'observe (known)', 'observe (bare)', 'retireLandmark', 'importState (corrupted)', 'new']) {
    assert.ok((r.counts[kind] ?? 0) > 50, `${kind}: only ${r.counts[kind] ?? 0} calls`);
    assert.ok((r.refused[kind] ?? 0) > 0, `${kind}: nothing was refused`);
    assert.ok(r.refused[kind] < r.counts[kind], `${kind}: everything was refused`);
  }
});

// ------------------------------------------------------------------------ pinned cases

test('the issue reproduction: predict(0.126, 1e9, 0.094) is refused, naming ω and the limit', () => {
  const f = new EkfSlam({ maxRange: 10.47 });
  const hash = f.stateHash();
  assert.throws(() => f.predict(0.126, 1e9, 0.094), (e) => e instanceof Error && /ω = 1000000000 rad\/s .*maxTurnRate = 50 rad\/s/.test(e.message));
  assert.throws(() => f.predict(60, 0, 0.1), /v = 60 m\/s .*maxSpeed = 50 m\/s/);
  assert.throws(() => f.observe([{ r: 1e4, phi: 0 }]), /r = 10000 m .*maxMeasurementRange = 1000 m/);
  assert.equal(f.stateHash(), hash);
  f.predict(0.126, 50, 0.094); // the limits themselves are plausible
  f.free();
});

test('checkCovariance reports the tolerance, and names the row of a snapshot Σ that is not a covariance', () => {
  const f = new EkfSlam();
  f.observe([{ r: 2, phi: 0.3, id: 1 }, { r: 1.5, phi: -0.4, id: 2 }]);
  assert.deepEqual(f.checkCovariance(), { ok: true, tolerance: 1e-9 });
  const state = JSON.parse(f.exportState());
  // Σ[5][3]: the two landmarks' x correlated by 1.01.
  const s = state.covariancePacked;
  s[15 + 3] = 1.01 * Math.sqrt(s[9] * s[20]);
  assert.throws(() => EkfSlam.importState(JSON.stringify(state)), /invalid state: Σ is not positive semi-definite within τ = 1e-9: row 5: the correlation matrix has an eigenvalue below/);
  s[20] = -1e-12;
  assert.throws(() => EkfSlam.importState(JSON.stringify(state)), /row 5: the variance Σ\[5\]\[5\] is negative/);
  f.free();
});

test('a snapshot claiming a huge dimension or maxLandmarks is refused before anything is allocated', () => {
  const f = new EkfSlam();
  f.observe([{ r: 2, phi: 0.3, id: 1 }]);
  const state = JSON.parse(f.exportState());
  f.free();
  const before = wasm.memory.buffer.byteLength;
  // 5000 landmarks would need a Σ of 400 MB; the snapshot holds the mean and Σ of one.
  const many = { ...state, landmarks: Array.from({ length: 5000 }, (_, i) => ({ ...state.landmarks[0], id: i })), nextAutoId: 5000 };
  many.config = { ...state.config, maxLandmarks: 5000 };
  assert.throws(() => EkfSlam.importState(JSON.stringify(many)), /invalid state: mean has 5 entries, 5000 landmarks need 10003/);
  // A cap whose Σ would not fit in wasm32's address space is refused as a config error.
  for (const cap of [100000, 4294967295]) {
    const huge = { ...state, config: { ...state.config, maxLandmarks: cap } };
    assert.throws(() => EkfSlam.importState(JSON.stringify(huge)), /invalid config field `maxLandmarks`: Σ for \d+ landmarks would not fit/);
  }
  // The landmark list itself is parsed (a few MB of text), nothing proportional to Σ.
  assert.ok(wasm.memory.buffer.byteLength - before < 16 * 2 ** 20, `memory grew by ${wasm.memory.buffer.byteLength - before} bytes`);
});

test('a snapshot from before the plausibility limits (no maxSpeed, …) imports with their defaults', () => {
  const f = new EkfSlam();
  f.observe([{ r: 2, phi: 0.3, id: 1 }]);
  const json = f.exportState();
  const old = JSON.parse(json);
  for (const k of ['maxSpeed', 'maxTurnRate', 'maxMeasurementRange', 'maxPosition']) delete old.config[k];
  const g = EkfSlam.importState(JSON.stringify(old));
  assert.equal(g.exportState(), json);
  f.free();
  g.free();
});
