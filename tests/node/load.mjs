// Loads the built package (pkg/) the way a Node page would: init() with the .wasm's bytes,
// for both of its modules (the main one, and pkg/runs/). Run `bash scripts/build-pkg.sh` first.
import { readFileSync } from 'node:fs';

const pkgUrl = new URL('../../pkg/', import.meta.url);
const mod = await import(new URL('ekf_slam.js', pkgUrl));
const exports = await mod.default({ module_or_path: readFileSync(new URL('ekf_slam_bg.wasm', pkgUrl)) });

const runsUrl = new URL('runs/', pkgUrl);
const runsMod = await import(new URL('ekf_slam_runs.js', runsUrl));
await runsMod.default({ module_or_path: readFileSync(new URL('ekf_slam_runs_bg.wasm', runsUrl)) });

export const slam = mod;
/** The package's runs module (`ekf-slam/runs`): the long runs and the real-data replay. */
export const runs = runsMod;
/** The instance's exports; `wasm.memory` is the module's linear memory. */
export const wasm = exports;
export const repoUrl = new URL('../../', import.meta.url);

/** The thrown Error of `fn`, asserting it is an Error. */
export function thrown(fn) {
  try {
    fn();
  } catch (e) {
    if (!(e instanceof Error)) throw new Error(`threw a non-Error: ${e}`);
    return e;
  }
  throw new Error('expected a throw');
}

/** Bit patterns of a Float64Array (or array), for exact comparisons (−0 ≠ 0, NaN = NaN). */
export function bits(a) {
  return Array.from(new BigUint64Array(Float64Array.from(a).buffer));
}
