// What crosses between the page and the widgets' workers: the single jobs a worker can
// run, each typed by one protocol (its request, its progress messages, its result), and
// their envelopes; and the messages of a pool worker, which runs the cells of the long
// runs (pool.ts).
import type { Modules } from './glue';
import type { ScalingJob } from './workers/scaling';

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
  scaling: ScalingJob;
}

/** Which of the package's modules each job runs on: the page compiles (or fetches) that one
 * and hands it to the job's worker. */
export const JOB_MODULES: { [K in keyof Jobs]: Jobs[K]['module'] } = {
  scaling: 'filter',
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

// ------------------------------------------------------------------ pools

/** A pool worker's first message: the compiled module of the package's `module` to
 * instantiate (it answers `ready`). */
export interface PoolInit {
  kind: 'init';
  module: WebAssembly.Module;
  job: keyof Modules;
}

/** Cells for a pool worker to run, one after the other: `new share(args[0], { cells:
 * indices }, ...args.slice(1))` of the module's exports, to its end (several only when
 * the task's cells are short). */
export interface PoolCell {
  kind: 'cell';
  /** The task of the pool run they belong to, and their indices among the task's cells. */
  task: number;
  indices: number[];
  share: string;
  args: unknown[];
}

/** What a pool worker posts: it is ready for cells; how far its cells are (work units,
 * first 0 as they start, counted against the first); the finished cells' partial result
 * and their time in the worker;
 * or the error that ended it. */
export type PoolEnvelope =
  | { kind: 'ready' }
  | { kind: 'progress'; task: number; index: number; units: number }
  | { kind: 'cell'; task: number; indices: number[]; partial: unknown; ms: number }
  | { kind: 'error'; message: string };
