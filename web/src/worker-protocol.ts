// What crosses between the page and the widgets' worker: the jobs it can run, each typed
// by one protocol (its request, its progress messages, its result), and the envelopes.
import type { Modules } from './glue';
import type { NeesJob } from './workers/nees';
import type { ScalingJob } from './workers/scaling';
import type { SeedPoolJob } from './workers/pool';
import type { LoopSweepJob } from './workers/loop-sweep';
import type { ClutterSweepJob, GateSweepJob } from './workers/sweeps';
import type { FiguresJob } from './workers/figures';

/** A job's protocol: the package module it runs on, the request the page sends, the
 * progress messages the worker posts along the way, and the result that ends the job. */
export interface Protocol {
  module: keyof Modules;
  request: unknown;
  progress: unknown;
  done: unknown;
}

/** Every job the worker runs, by name. A new job: its module in workers/, its entry here,
 * in `JOB_MODULES` and in the table of workers/jobs.worker.ts. */
export interface Jobs {
  nees: NeesJob;
  scaling: ScalingJob;
  seedPool: SeedPoolJob;
  loopSweep: LoopSweepJob;
  gateSweep: GateSweepJob;
  clutterSweep: ClutterSweepJob;
  figures: FiguresJob;
}

/** Which of the package's modules each job runs on: the page compiles (or fetches) that one
 * and hands it to the job's worker. */
export const JOB_MODULES: { [K in keyof Jobs]: Jobs[K]['module'] } = {
  nees: 'filter',
  scaling: 'filter',
  seedPool: 'runs',
  loopSweep: 'runs',
  gateSweep: 'runs',
  clutterSweep: 'runs',
  figures: 'runs',
};

/** A job's code, in the worker: gets its package module (instantiated in the worker from
 * the page's compiled module), the request and a way to post progress; returns (or
 * resolves to) the result. An exception is the job's error. */
export type Job<P extends Protocol> = (
  ekf: Modules[P['module']],
  request: P['request'],
  progress: (m: P['progress']) => void,
) => P['done'] | Promise<P['done']>;

/** The page's one message to a fresh worker. */
export interface Start<K extends keyof Jobs> {
  /** The page's compiled wasm module (the job's, `JOB_MODULES[job]`): the worker
   * instantiates it and fetches nothing. */
  module: WebAssembly.Module;
  job: K;
  request: Jobs[K]['request'];
}

/** What the worker posts: progress, the result, or the error that ended the job. */
export type Envelope<P extends Protocol> =
  | { kind: 'progress'; progress: P['progress'] }
  | { kind: 'done'; done: P['done'] }
  | { kind: 'error'; message: string };
