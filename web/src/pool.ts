// A long run on a pool of Web Workers: the package splits each of its runners into cells
// (independent seeded runs), every worker instantiates the page's compiled module once
// and runs the cells it is handed one by one (the package's `…Share` class over one
// cell), and each cell's partial result comes back to the page, which hands it as it is
// to the run's merge (the package's `…Merge` class, on the page's own instance). The
// merge takes every output in the one-worker run's order, so the result is that run's,
// bit for bit, on any number of workers; the page computes nothing but the hand-out.
//
// Cells are handed out as workers ask for them, in the order the merge wants them (the
// slow cells first among those needed together), each worker holding one hand-out ahead
// so that it never waits on the page. The cells of a sweep's next point, where the sweep
// may stop, are work the run may throw away: they go only to a worker that would wait
// otherwise, and nothing is queued behind them, so that no needed cell waits on one. Once every merge has what it needs, every worker is ended, with the
// cells still running past a stop. One progress fraction over every cell; Stop, a new
// run or an error ends every worker; a worker that dies (or that the page's
// Content-Security-Policy refuses) is reported once, in the widget's words, as a single
// job's was.
import { FaultError, errorMessage } from './faults';
import { instance, wasmModule } from './wasm';
import { listenForRefusals, refusedSince, workerScript, type JobWords } from './worker-job';
import type { Modules } from './glue';
import type { PoolCell, PoolEnvelope } from './worker-protocol';
import { MAX_WORKERS } from './attributes';
import type { PoolStats } from './api-types';

export type { PoolStats };

/** What the pool needs of a package merge class (`SeedPoolMerge`, `FigureTableMerge`, …). */
export interface Merge {
  add(partial: never): void;
  readonly isDone: boolean;
  wanted(): Uint32Array;
  needed(): Uint32Array;
  setRunning(index: number, units?: number): void;
  readonly progress: number;
  free(): void;
}

/** One computation of a pool run: a package runner, its merge built on the page's
 * instance, and how a worker builds a share of its cells. */
export interface PoolTask<M extends keyof Modules, G extends Merge> {
  /** The merge, on the page's instance of the module. */
  merge(ekf: Modules[M]): G;
  /** The share class a worker builds for a cell (`'GateSweepShare'`). */
  share: string;
  /** The share's constructor arguments around the share itself: `[config, ...rest]` is
   * called as `new Share(config, { cells: [index] }, ...rest)`. Read when a cell is handed
   * out, with the merge as it is then (the figure table's F7 loop is known once F4 is in). */
  args(merge: G): unknown[];
}

export interface PoolHandlers<G extends Merge> {
  /** The fraction of every task's work in, in [0, 1). */
  progress(fraction: number): void;
  /** Task `task`'s merge took cells `cells.indices`, which ran `cells.ms` in their worker
   * together (the merge's result may have grown); the merges (one per task) are valid
   * during the call. */
  merged(task: number, merges: G[], cells: { indices: number[]; ms: number }): void;
  /** Every merge is done; the merges are valid during the call, freed after it. */
  done(merges: G[], stats: PoolStats): void;
  /** The run failed: a `FaultError` in the widget's words, or the package's error (a
   * merge that refused its config or a partial). */
  error(e: unknown): void;
}

/** "on 4 workers": how a widget says what a run used. */
export function onWorkers(n: number): string {
  return `on ${n} worker${n === 1 ? '' : 's'}`;
}

/** How many workers a run uses: the reader's logical cores, at most `cap` (the widget's
 * `workers` attribute), at most MAX_WORKERS and at most the cells there are. */
export function workerCount(cap: number, cells: number): number {
  const cores = (typeof navigator !== 'undefined' && navigator.hardwareConcurrency) || 1;
  return Math.max(1, Math.min(cores, cap, MAX_WORKERS, cells));
}

interface Slot {
  worker: Worker;
  /** Hand-outs it holds, the first running; `maybe`: cells the run may not need. */
  queue: { task: number; indices: number[]; maybe: boolean }[];
  ready: boolean;
}

/** Hand-outs each worker holds: the one it runs and the next. */
const AHEAD = 2;

/** A hand-out is about this long (ms) at least: a task whose cells take a few
 * milliseconds each hands them out several at a time (by the mean time of its cells so
 * far, at most MAX_BATCH), so that messages and merges per cell do not add up. */
const HAND_OUT_MS = 50;
const MAX_BATCH = 32;

/** The page hears a pool's progress at most this often (ms). Every redraw of the page is
 * work for the cores the workers run on: in a software-rendered browser on two cores,
 * redrawing a widget's progress at every frame costs a worker about a core's worth. */
export const POOL_PROGRESS_MS = 250;

/** A clock for a pool's `merged` handler: `due()` is true at most every
 * POOL_PROGRESS_MS, so that a handler reads a merge's result (a copy of everything in so
 * far) and redraws a few times a second, not after each of hundreds of small cells; the
 * `done` handler draws the final result. With `waitFirst` (a widget's redraws) the first
 * `due()` comes POOL_PROGRESS_MS after the clock is made, a run's start: starting the
 * workers and taking their first cells is the page's busiest moment, and a redraw on top
 * of it would make one stall of the two. Without it (the pool's progress reports) the
 * first is due at once, so that even a run shorter than that reports its progress. */
export function redrawClock(waitFirst = false): { due(): boolean } {
  let last = waitFirst ? performance.now() : -Infinity;
  return {
    due() {
      const now = performance.now();
      if (now - last < POOL_PROGRESS_MS) return false;
      last = now;
      return true;
    },
  };
}

export class CellPool {
  private slots: Slot[] = [];
  private merges: Merge[] = [];
  private current: object | null = null;

  constructor(private readonly words: JobWords) {}

  /** Whether a run is under way. */
  get running(): boolean {
    return this.current !== null;
  }

  /** Starts `tasks` on the package's `module`, ending a run still under way; `cap` caps
   * the workers (see `workerCount`). */
  start<M extends keyof Modules, G extends Merge>(module: M, tasks: PoolTask<M, G>[], cap: number, on: PoolHandlers<G>): void {
    this.stop();
    const token = {};
    this.current = token;
    listenForRefusals();
    const t0 = performance.now();
    const stats: PoolStats = { workers: 0, seconds: 0, setupSeconds: 0, mainSeconds: 0, cellSeconds: 0, longestCellSeconds: 0, cells: 0 };
    let firstCell = -1;
    const live = () => this.current === token;
    const fail = (e: unknown) => {
      if (!live()) return;
      this.stop();
      on.error(e);
    };
    const workerFault = (what: string, detail: string) =>
      fail(
        refusedSince(t0)
          ? new FaultError({
              kind: 'worker',
              what: `${this.words.name} cannot run: this page’s Content-Security-Policy does not allow its background worker.`,
              todo: 'Tell the page’s author to allow `worker-src blob:` in the page’s Content-Security-Policy.',
              detail: `${detail} (Content-Security-Policy: a worker from a blob: URL was refused)`,
            })
          : new FaultError({ kind: 'worker', what, todo: this.words.retry, detail }),
      );
    let merges: G[] = [];
    /** Runs `f` as the page's work of this run (its time counts as the page's); an
     * exception (a merge refusing a partial) ends the run. */
    const onPage = (f: () => void) => {
      const t = performance.now();
      try {
        f();
      } catch (e) {
        fail(e);
      }
      stats.mainSeconds += (performance.now() - t) / 1000;
    };
    const handed = new Set<string>();
    const key = (task: number, index: number) => `${task}:${index}`;
    const allDone = () => merges.every((m) => m.isDone);
    const progress = () => merges.reduce((s, m) => s + m.progress, 0) / merges.length;
    const heard = redrawClock();
    /** Tells the page the progress, unless it heard less than POOL_PROGRESS_MS ago. */
    const report = () => {
      if (heard.due()) on.progress(progress());
    };

    /** Per task, the cells done and their time in the workers (ms). */
    const timed = tasks.map(() => ({ cells: 0, ms: 0 }));
    /** How many cells of task `t` one hand-out holds: one until a cell has come back. */
    const batch = (t: number) => {
      const { cells, ms } = timed[t];
      if (!cells || ms <= 0) return 1;
      return Math.max(1, Math.min(MAX_BATCH, Math.floor(HAND_OUT_MS / (ms / cells))));
    };
    /** The next cells no worker holds, in the order the first task that has any lists
     * them: among the cells its merge `needed()` (`maybe` false) or, with `maybe`, among
     * all it `wanted()`. */
    const nextCells = (maybe: boolean): PoolCell | null => {
      for (let t = 0; t < merges.length; t++) {
        const m = merges[t];
        if (m.isDone) continue;
        const indices: number[] = [];
        const most = batch(t);
        for (const index of maybe ? m.wanted() : m.needed()) {
          if (handed.has(key(t, index))) continue;
          indices.push(index);
          if (indices.length === most) break;
        }
        if (indices.length) return { kind: 'cell', task: t, indices, share: tasks[t].share, args: tasks[t].args(m) };
      }
      return null;
    };
    /** Hands `slot` needed cells up to AHEAD hand-outs; a worker with nothing to do gets
     * cells the run may not need, and nothing behind them. */
    const fill = (slot: Slot) => {
      if (!slot.ready) return;
      while (slot.queue.length < AHEAD && !slot.queue.some((q) => q.maybe)) {
        let c = nextCells(false);
        const maybe = !c && slot.queue.length === 0;
        if (maybe) c = nextCells(true);
        if (!c) break;
        for (const index of c.indices) handed.add(key(c.task, index));
        slot.queue.push({ task: c.task, indices: c.indices, maybe });
        slot.worker.postMessage(c);
      }
    };
    const finish = () => {
      stats.seconds = (performance.now() - t0) / 1000;
      stats.setupSeconds = Math.max(0, (firstCell - t0) / 1000);
      // The workers first (one may still run a cell past a stop), then the result.
      for (const s of this.slots) s.worker.terminate();
      this.slots = [];
      try {
        on.done(merges, stats);
      } finally {
        this.stop();
      }
    };

    Promise.all([instance(module), wasmModule(module), workerScript()]).then(
      ([ekf, compiled, url]) => {
        if (!live()) return;
        onPage(() => {
          merges = tasks.map((t) => t.merge(ekf));
          this.merges = merges;
        });
        if (!live()) return;
        const wanted = merges.reduce((n, m) => n + m.wanted().length, 0);
        const count = workerCount(cap, wanted);
        stats.workers = count;
        if (allDone()) return onPage(finish);
        for (let w = 0; w < count; w++) {
          let worker: Worker;
          try {
            worker = new Worker(url, { type: 'module', name: `${this.words.name}, worker ${w + 1}` });
          } catch (e) {
            workerFault(`${this.words.name} could not start its background worker.`, errorMessage(e));
            return;
          }
          const slot: Slot = { worker, queue: [], ready: false };
          this.slots.push(slot);
          worker.onmessage = (ev: MessageEvent<PoolEnvelope>) => {
            if (!live()) return;
            const m = ev.data;
            onPage(() => {
              if (m.kind === 'ready') {
                slot.ready = true;
                fill(slot);
              } else if (m.kind === 'progress') {
                if (firstCell < 0) firstCell = performance.now();
                merges[m.task].setRunning(m.index, m.units);
                report();
              } else if (m.kind === 'cell') {
                slot.queue.shift();
                stats.cells += m.indices.length;
                stats.cellSeconds += m.ms / 1000;
                // A hand-out of several cells is of short ones: the longest is that of one.
                if (m.indices.length === 1) stats.longestCellSeconds = Math.max(stats.longestCellSeconds, m.ms / 1000);
                timed[m.task].cells += m.indices.length;
                timed[m.task].ms += m.ms;
                const merge = merges[m.task];
                if (!merge.isDone) {
                  merge.add(m.partial as never);
                  on.merged(m.task, merges, { indices: m.indices, ms: m.ms });
                }
                if (allDone()) return finish();
                // The merges may want other cells now (a sweep that stopped wants none).
                for (const s of this.slots) fill(s);
                report();
              } else {
                workerFault(`${this.words.name} stopped on an error.`, m.message);
              }
            });
          };
          worker.onerror = (ev: ErrorEvent) => {
            ev.preventDefault();
            workerFault(`${this.words.name} stopped: its background worker failed.`, ev.message || 'the worker died');
          };
          worker.onmessageerror = () =>
            workerFault(`${this.words.name} stopped: its background worker sent a message that could not be read.`, 'messageerror');
          worker.postMessage({ kind: 'init', module: compiled, job: module });
        }
      },
      (e: unknown) => {
        if (!live()) return;
        // The wasm module or the worker's script did not load: that fault, as it is.
        fail(
          e instanceof FaultError
            ? e
            : new FaultError({ kind: 'worker', what: `${this.words.name} could not start its background worker.`, todo: this.words.retry, detail: errorMessage(e) }),
        );
      },
    );
  }

  /** Ends the run under way, if any: terminates every worker and frees the merges. */
  stop(): void {
    for (const s of this.slots) s.worker.terminate();
    this.slots = [];
    for (const m of this.merges) m.free();
    this.merges = [];
    this.current = null;
  }
}
