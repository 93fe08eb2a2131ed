// Exercise 5 over loop lengths, off the main thread: the Rust LoopLengthSweep runs batches
// of M-run NEES Monte Carlos at every loop length of the sweep and reads each by the NEES
// lab's one rule. The worker posts the progress after each chunk, with the finished loop
// lengths whenever one more is done (so the page draws the curve as it grows), and the
// sweep's result at the end.
import type { LoopLengthSweepConfig, LoopLengthSweepResult } from '../../../pkg/runs/ekf_slam_runs.js';
import type { Job } from '../worker-protocol';
import { advanceToEnd } from './advance';

/** What the page asks and what this job answers. */
export interface LoopSweepJob {
  module: 'runs';
  request: LoopLengthSweepConfig;
  /** Run-steps done over the estimate of all; `partial` when a loop length was finished
   * since the last message. */
  progress: { fraction: number; partial?: LoopLengthSweepResult };
  done: LoopLengthSweepResult;
}

export const loopSweepJob: Job<LoopSweepJob> = (ekf, req, progress) => {
  const sweep = new ekf.LoopLengthSweep(req);
  try {
    let lengths = 0;
    advanceToEnd(
      (budget) => sweep.advance(budget),
      (fraction) => {
        const r = sweep.result();
        const grown = r.points.length > lengths;
        lengths = r.points.length;
        progress(grown ? { fraction, partial: r } : { fraction });
      },
    );
    return sweep.result();
  } finally {
    sweep.free();
  }
};
