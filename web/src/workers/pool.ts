// Exercise 4 over seeds, off the main thread: the Rust SeedPool drives the loop lab's laps
// honest and diagonal-only for seeds firstSeed, firstSeed + 1, … and pools the claimed map
// σ and the map RMSE at every lap's end as the figure table's F1 does. The worker posts
// the progress fraction after each chunk and the pool's result at the end.
import type { SeedPoolConfig, SeedPoolResult } from '../../../pkg/runs/ekf_slam_runs.js';
import type { Job } from '../worker-protocol';
import { advanceToEnd } from './advance';

/** What the page asks and what this job answers. */
export interface SeedPoolJob {
  module: 'runs';
  /** The pool's config as the package takes it (the world's fields, seeds, laps). */
  request: SeedPoolConfig;
  /** Frames done over frames in all, and the seeds finished. */
  progress: { fraction: number; seedsDone: number };
  done: SeedPoolResult;
}

export const seedPoolJob: Job<SeedPoolJob> = (ekf, req, progress) => {
  const pool = new ekf.SeedPool(req);
  try {
    advanceToEnd(
      (budget) => pool.advance(budget),
      (fraction) => progress({ fraction, seedsDone: pool.seedsDone }),
    );
    return pool.result();
  } finally {
    pool.free();
  }
};
