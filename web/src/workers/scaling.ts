// The w14.3 measurement, off the main thread: for N = 10, 14, 20, 30, 50, 70, 100, …
// (steps of about √2 that land on the table's 10², 10³, so those rows get a measurement)
// the Rust ScalingMeter builds a filter with N landmarks by running it and times
// observation updates with this worker's performance.now(); the schedule stops once one
// update takes `maxMs` or the next dense Σ would pass `maxMb`.
import { scalingFit, scalingPoint, type ScalingFit, type ScalingPoint } from '../labs';
import type { Job } from '../worker-protocol';

export interface ScalingRequest {
  seed: number;
  /** Stop once one update takes this long, ms. */
  maxMs: number;
  /** Stop before a dense Σ would pass this size, MB. */
  maxMb: number;
  /** The largest N to measure. */
  maxN: number;
}

/** What the page asks and what this job answers. */
export interface ScalingJob {
  module: 'filter';
  request: ScalingRequest;
  /** N about to be measured; then its point and the Rust fit over every point so far
   * (null under three points). */
  progress: { type: 'measuring'; n: number } | { type: 'point'; point: ScalingPoint; fit: ScalingFit | null };
  /** Why the schedule stopped, in words for the page. */
  done: { reason: string };
}

/** Timed work per point: the clock of a page that is not cross-origin isolated ticks in
 * 0.1 ms, so small N repeat the update until the timed span is far above that. */
const TARGET_MS = 30;

const MANTISSAS = [1, 1.4, 2, 3, 5, 7];
const schedule = (i: number) => Math.round(10 * MANTISSAS[i % 6] * 10 ** Math.floor(i / 6));

const denseBytes = (n: number) => (3 + 2 * n) ** 2 * 8;

export const scalingJob: Job<ScalingJob> = (ekf, req, progress) => {
  // The largest N the Rust meter measures: past it, it throws.
  const maxN = Math.min(req.maxN, ekf.ScalingMeter.maxLandmarks);
  let predictedMs = 0.002;
  const points: ScalingPoint[] = [];
  for (let i = 0; ; i++) {
    const n = schedule(i);
    if (denseBytes(n) > req.maxMb * 1e6) return { reason: `a dense Σ at N = ${n} would pass ${req.maxMb} MB` };
    if (n > maxN) return { reason: `reached the largest N, ${maxN}` };
    const updates = Math.max(3, Math.min(100000, Math.ceil(TARGET_MS / predictedMs)));
    progress({ type: 'measuring', n });
    const p = scalingPoint(ekf, n, req.seed, updates);
    points.push(p);
    // The Rust fit over every point so far, so the page's curve, exponent and
    // projections are the meter's own numbers.
    progress({ type: 'point', point: p, fit: scalingFit(ekf, points) });
    if (p.msPerUpdate >= req.maxMs) return { reason: `one update took ${p.msPerUpdate.toFixed(0)} ms at N = ${n}` };
    const next = schedule(i + 1);
    predictedMs = Math.max(1e-4, p.msPerUpdate) * ((3 + 2 * next) / (3 + 2 * n)) ** 2;
  }
};
