// Exercises 6 and 7 over many seeds, off the main thread: the Rust GateSweep (duplicates
// and wrong associations after three laps against γ_gate) and ClutterSweep (false
// landmarks after 500 steps against the clutter rate, with and without the provisional
// list). Each posts its finished points as it goes, so the page draws the curve growing.
import type { ClutterSweepConfig, ClutterSweepResult, GateSweepConfig, GateSweepResult } from '../../../pkg/runs/ekf_slam_runs.js';
import type { Job } from '../worker-protocol';
import { runInChunks } from './chunks';

/** What the page asks and what this job answers: one sweep per config, in turn (the same
 * gates and seeds, say, under two association modes). */
export interface GateSweepJob {
  module: 'runs';
  request: { configs: GateSweepConfig[] };
  /** The fraction of every sweep done, and each sweep's gates finished so far. */
  progress: { fraction: number; results: GateSweepResult[] };
  done: GateSweepResult[];
}

export interface ClutterSweepJob {
  module: 'runs';
  request: { config: ClutterSweepConfig };
  /** The fraction done (the package's estimate, which grows with the maps), and the rates
   * finished so far. */
  progress: { fraction: number; result: ClutterSweepResult };
  done: ClutterSweepResult;
}

export const gateSweepJob: Job<GateSweepJob> = (ekf, req, progress) => {
  const done: GateSweepResult[] = [];
  const k = req.configs.length;
  req.configs.forEach((config, i) => {
    const sweep = new ekf.GateSweep(config);
    try {
      runInChunks(sweep, (f) => progress({ fraction: (i + f) / k, results: [...done, sweep.result()] }));
      done.push(sweep.result());
    } finally {
      sweep.free();
    }
  });
  return done;
};

export const clutterSweepJob: Job<ClutterSweepJob> = (ekf, req, progress) => {
  const sweep = new ekf.ClutterSweep(req.config);
  try {
    runInChunks(sweep, (fraction) => progress({ fraction, result: sweep.result() }));
    return sweep.result();
  } finally {
    sweep.free();
  }
};
