// The w14.2 Monte Carlo, off the main thread: builds the Rust NeesLab (one per requested
// linearization, in turn) and advances it in chunks, posting the progress fraction after
// each, so the page stays responsive and shows a live progress bar. A new request simply
// replaces the worker (the page terminates the old one), so there is no cancellation
// protocol to get wrong.
import { neesRuns, type NeesRequest, type NeesResult } from '../labs';
import type { Job } from '../worker-protocol';

/** What the page asks and what this job answers. */
export interface NeesJob {
  module: 'filter';
  request: NeesRequest;
  /** The fraction of all the requested runs done so far, in [0, 1]. */
  progress: { fraction: number };
  /** One result per requested linearization, in the request's order. */
  done: NeesResult[];
}

export const neesJob: Job<NeesJob> = (ekf, req, progress) => neesRuns(ekf, req, (fraction) => progress({ fraction }));
