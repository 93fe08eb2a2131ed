// The package's two modules' JavaScript, by name: wasm-bindgen's `init` of each and its
// exports. The page (wasm.ts) and the worker (workers/jobs.worker.ts) both pick a module
// from this one table.
import init, * as ekf from '../../pkg/ekf_slam.js';
import initRuns, * as runs from '../../pkg/runs/ekf_slam_runs.js';

export type Ekf = typeof ekf;
export type Runs = typeof runs;
/** The package's modules, by name. */
export interface Modules {
  filter: Ekf;
  runs: Runs;
}

/** wasm-bindgen's `init` of either module, as the page and the worker call it. */
type Init = (options: { module_or_path: WebAssembly.Module | Promise<WebAssembly.Module> }) => Promise<unknown>;

export const GLUE: { [M in keyof Modules]: { init: Init; exports: Modules[M] } } = {
  filter: { init, exports: ekf },
  runs: { init: initRuns, exports: runs },
};
