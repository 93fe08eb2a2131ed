// The exported state's JSON format ("ekf-slam-state", version 1) as files: states exported
// by an earlier build, committed under tests/node/fixtures/, import and export again byte
// for byte, and the imported filter holds exactly the numbers of the file.
import test from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';
import { slam, bits, thrown } from './load.mjs';

const { EkfSlam } = slam;
const dir = new URL('fixtures/', import.meta.url);
const files = readdirSync(dir).filter((f) => f.startsWith('state-') && f.endsWith('.json'));

/** FNV-1a (64-bit) over the little-endian bytes of every double, as stateHash computes it. */
function fnv(values) {
  let h = 0xcbf29ce484222325n;
  const bytes = new Uint8Array(Float64Array.from(values).buffer);
  for (const b of bytes) {
    h ^= BigInt(b);
    h = (h * 0x100000001b3n) & 0xffffffffffffffffn;
  }
  return h.toString(16).padStart(16, '0');
}

/** The state text `exported` with the config keys `added` (and their values) cut out. */
function withoutKeys(exported, added) {
  let text = exported;
  for (const k of added) {
    const value = JSON.stringify(JSON.parse(exported).config[k]);
    const cut = text.replace(`,"${k}":${value}`, '');
    assert.notEqual(cut, text, `config.${k} is written as ${value}`);
    text = cut;
  }
  return text;
}

test('committed state files import and export again byte for byte', () => {
  assert.ok(files.length >= 3, `state fixtures in ${dir.pathname}`);
  const defaults = new EkfSlam().config();
  for (const name of files) {
    const json = readFileSync(new URL(name, dir), 'utf8');
    const state = JSON.parse(json);
    assert.equal(state.format, 'ekf-slam-state', name);
    assert.equal(state.version, 1, name);
    const f = EkfSlam.importState(json);
    // A config key newer than the file is read as its default and written out; with
    // those keys cut, the export is the file.
    const exported = f.exportState();
    const added = Object.keys(JSON.parse(exported).config).filter((k) => !(k in state.config));
    for (const k of added) assert.deepEqual(f.config()[k], defaults[k], `${name}: config.${k} is its default`);
    assert.equal(withoutKeys(exported, added), json, name);
    assert.deepEqual(bits(f.mean()), bits(state.mean), name);
    assert.equal(f.stateHash(), fnv([...state.mean, ...state.covariancePacked]), name);
    assert.equal(f.landmarkCount, state.landmarks.length, name);
    assert.deepEqual(f.candidates(), state.candidates, name);
    const config = f.config();
    for (const [k, v] of Object.entries(state.config)) assert.deepEqual(config[k], v, `${name}: config.${k}`);
    f.free();
  }
});

test('the fixtures cover the format: candidates, associated landmarks, every non-default mode', () => {
  const states = files.map((name) => JSON.parse(readFileSync(new URL(name, dir), 'utf8')));
  assert.ok(states.some((s) => s.candidates.length > 0), 'a state with candidates');
  assert.ok(states.some((s) => s.landmarks.some((l) => l.associated)), 'a landmark born by association');
  assert.ok(states.some((s) => s.landmarks.some((l) => !l.associated)), 'a landmark of known id');
  const configs = states.map((s) => s.config);
  for (const [k, v] of [['linearization', 'rightInvariant'], ['linearization', 'firstEstimates'], ['updateMode', 'joint'], ['metric', 'mahalanobis']]) {
    assert.ok(configs.some((c) => c[k] === v), `${k}: ${v}`);
  }
  // −0 survives the file (the JSON keeps its sign).
  assert.ok(configs.some((c) => Object.is(c.initialPose[0], -0)), 'an initialPose of −0');
});

test('importState refuses an unknown key in every object of a state, at any depth, naming it', () => {
  for (const file of files) {
    const json = readFileSync(new URL(file, dir), 'utf8');
    // Every object of the exported state (the top, config, each landmark and candidate), by
    // path; the key goes in as text so the numbers stay the file's (−0 included).
    const objects = [];
    const walk = (v, path) => {
      if (Array.isArray(v)) v.forEach((x, i) => walk(x, `${path}[${i}]`));
      else if (v && typeof v === 'object') {
        objects.push(path);
        for (const [k, x] of Object.entries(v)) walk(x, path ? `${path}.${k}` : k);
      }
    };
    walk(JSON.parse(json), '');
    assert.ok(objects.some((p) => p.startsWith('landmarks[')) && objects.includes('config'), `${file}: ${objects.join(' ')}`);
    for (const path of objects) {
      // The n-th '{' of the text opens the n-th object of the walk (both in document order).
      const n = objects.indexOf(path);
      let at = -1;
      for (let k = 0; k <= n; k++) at = json.indexOf('{', at + 1);
      const text = `${json.slice(0, at + 1)}"bogusKey":1,${json.slice(at + 1)}`;
      assert.match(thrown(() => EkfSlam.importState(text)).message, /unknown field `bogusKey`/, `${file}: at ${path || 'the top'}`);
    }
  }
});

test('importState refuses another format or version, unknown and missing keys, naming them', () => {
  const json = readFileSync(new URL(files[0], dir), 'utf8');
  const cases = [
    [json.replace('"format":"ekf-slam-state"', '"format":"ekf-slam-map"'), /invalid state JSON: format Some\("ekf-slam-map"\) version Some\(1\), expected "ekf-slam-state" version 1/],
    [json.replace('"version":1', '"version":2'), /version Some\(2\)/],
    [json.replace('"format":"ekf-slam-state",', ''), /format None/],
    [json.replace('"nextAutoId"', '"nextAutoID"'), /invalid state JSON: unknown field `nextAutoID`/],
    [json.replace('"sigmaR"', '"sigma_r"'), /invalid state JSON: config: unknown field `sigma_r`/],
    [json.replace(/,"poseFirst":\[[^\]]*\]/, ''), /invalid state JSON: missing field `poseFirst`/],
    [json + ' {}', /invalid state JSON: .*after JSON/],
    ['[]', /invalid state JSON/],
  ];
  for (const [text, message] of cases) {
    assert.notEqual(text, json);
    assert.match(thrown(() => EkfSlam.importState(text)).message, message);
  }
  // Key order is free: the header last imports the same filter. (Moved as text: JSON.stringify
  // would turn −0 into 0.)
  const head = '"format":"ekf-slam-state","version":1,';
  assert.ok(json.startsWith('{' + head));
  const reordered = '{' + json.slice(1 + head.length, -1) + ',' + head.slice(0, -1) + '}';
  const f = EkfSlam.importState(json);
  const g = EkfSlam.importState(reordered);
  assert.equal(g.exportState(), f.exportState());
  f.free();
  g.free();
});
