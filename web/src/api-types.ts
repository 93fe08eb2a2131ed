// The widgets' public types: what their properties hold and what their events carry.
// Types only (no code): the elements are typed against them, and the package's
// `widgets/api-types.d.ts` is this file's declarations (web/vite.widgets.config.ts emits
// them with TypeScript, the package's own module paths in place of ../../pkg/).
import type {
  LoopLabConfig,
  NeesLabConfig,
  NeesSnapshot,
  PoisonedSnapshot,
  PoisonedWebConfig,
  ScalingFit,
  ScalingPoint,
} from '../../pkg/ekf_slam.js';
import type {
  ClutterSweepResult,
  FigureRow,
  GateSweepResult,
  LoopLengthSweepResult,
  SeedPoolResult,
  UtiasSummary,
} from '../../pkg/runs/ekf_slam_runs.js';

export type { ClutterSweepResult, FigureRow, GateSweepResult, LoopLengthSweepResult, SeedPoolResult, UtiasSummary };

// ------------------------------------------------------------------ states

/** An element's `state` (and its `data-state` attribute), the same words for every element:
 * - `deferred`: waiting to come near the viewport before it loads anything (`<ekf-real-data>`);
 * - `loading`: fetching what it needs (the wasm module, the recorded run);
 * - `ready`: loaded, nothing under way;
 * - `running`: a run under way (a Monte Carlo, a sweep, a seed pool, a measurement, the
 *   figure table) or playing;
 * - `error`: a fault is shown over the widget (its `ekf-fault` event said which). */
export type WidgetState = 'deferred' | 'loading' | 'ready' | 'running' | 'error';

/** One run's state, in its `data-<run>-state` attribute: `idle` before the first, then
 * `running`, and `done`, `stopped` (by the reader, a new run or the element leaving the
 * page) or `error`. */
export type RunState = 'idle' | 'running' | 'done' | 'stopped' | 'error';

// ------------------------------------------------------------------ results

/** Where the filter linearizes: the textbook EKF and the chapter's first exit's two variants. */
export type Linearization = NonNullable<NeesLabConfig['linearization']>;

/** The snapshot fields a finished Monte Carlo reports, as the package's lab computes them. */
export type NeesSummary = Pick<
  NeesSnapshot,
  | 'band'
  | 'singleBand'
  | 'insideFraction'
  | 'overallMean'
  | 'lastThirdMean'
  | 'staysOut'
  | 'lastInsideStep'
  | 'singleInsideFraction'
  | 'singleInsideMeanBand'
  | 'runsForHalfBand'
>;

/** One filter's finished Monte Carlo: its curves per step and the lab's summary. */
export interface NeesResult extends NeesSummary {
  linearization: Linearization;
  /** 1, 2, …, the steps of the curves. */
  steps: Float64Array;
  /** Mean pose NEES over the runs, per step. */
  mean: Float64Array;
  /** Run 1's NEES per step. */
  single: Float64Array;
}

/** A scaling measurement: the points timed, the Rust fit over them and why it stopped. */
export interface ScalingResult {
  points: ScalingPoint[];
  /** ms ≈ c0 + c1 N + c2 N² and its log-log exponent (null under three points). */
  fit: ScalingFit | null;
  /** Why the schedule stopped, in words. */
  reason: string;
}

/** The figure table so far (or done): its rows in order and how many pass. */
export interface FigureTableResult {
  rows: FigureRow[];
  rowsPassed: number;
  rowsTotal: number;
  /** The smaller Monte Carlo: the rows are not the full table's numbers. */
  quick: boolean;
  /** Seconds each figure took, by figure ("F1"). */
  figureSeconds: Record<string, number>;
}

/** The results of each element's runs, by run name (`detail.run` of its `ekf-run-*` events;
 * the last one of each in its `<run>Result` property). */
export interface LoopLabRuns {
  /** Exercise 4 over seeds: every seed's claim and error, and the pool. */
  seedPool: SeedPoolResult;
}
export interface NeesChartRuns {
  /** One entry per filter driven (the standard EKF first). */
  monteCarlo: NeesResult[];
  loopSweep: LoopLengthSweepResult;
}
export interface ScalingMeterRuns {
  scaling: ScalingResult;
}
export interface PoisonedWebRuns {
  /** Individual ML, then JCBB, on the same seeds and gates. */
  gateSweep: GateSweepResult[];
  clutterSweep: ClutterSweepResult;
}
export interface RealDataRuns {
  /** The scores over the whole recorded run. */
  replay: UtiasSummary;
}
export interface FiguresRuns {
  figures: FigureTableResult;
}

// ------------------------------------------------------------------ lap readouts

/** The loop lab's readouts at a lap's end. */
export interface LoopLapReadouts {
  /** Claimed map σ (m): RMS of the landmarks' marginal σ. */
  claimedSigmaM: number;
  /** The map's actual RMSE against the beacons (m). */
  mapRmseM: number;
  /** RMSE over claimed σ. */
  ratio: number;
  /** Pose σ = √((σx² + σy²)/2) (m). */
  poseSigmaM: number;
  landmarkCount: number;
}

/** The poisoned web's counters, as the package names them. */
export type PoisonedCounters = Pick<
  PoisonedSnapshot,
  | 'landmarkCount'
  | 'candidateCount'
  | 'duplicates'
  | 'falseLandmarks'
  | 'unmappedBeacons'
  | 'wrongAssociations'
  | 'retirements'
  | 'births'
  | 'matches'
  | 'rejections'
>;

// ------------------------------------------------------------------ configs

/** What the loop lab runs now (its `config`). */
export type LoopLabSettings = Required<Pick<LoopLabConfig, 'seed' | 'straightLengthM' | 'diagonalOnly'>>;
/** What the NEES chart's Monte Carlo runs with (its `config`). */
export interface NeesChartSettings {
  seed: number;
  straightLengthM: number;
  runs: number;
  /** One Monte Carlo per entry, on the same seeds. */
  linearizations: Linearization[];
}
/** What the scaling meter measures with (its `config`). */
export interface ScalingMeterSettings {
  seed: number;
  /** Stop once one update takes this long, ms. */
  maxMs: number;
  /** Stop before a dense Σ would pass this size, MB. */
  maxMb: number;
  /** The largest N to measure. */
  maxN: number;
}
/** What the poisoned web runs now (its `config`). */
export type PoisonedWebSettings = Required<
  Pick<PoisonedWebConfig, 'seed' | 'straightLengthM' | 'clutterRate' | 'gate' | 'provisional' | 'association'>
>;
/** What the real-data widget replays (its `config`). */
export interface RealDataSettings {
  mode: 'known' | 'unknown';
  /** The export's URL, as fetched. */
  src: string;
}
/** What the figure table computes (its `config`). */
export interface FiguresSettings {
  quick: boolean;
}

// ------------------------------------------------------------------ events

/** `ekf-state-change`: the element's `state` changed. */
export interface StateChangeDetail {
  state: WidgetState;
  previous: WidgetState;
}

type Keys<Runs> = Extract<keyof Runs, string>;

/** `ekf-run-start`: a run began (a new one replaces one under way, which stops first). */
export interface RunStartDetail<R extends string = string> {
  run: R;
}
/** `ekf-run-progress`: how far the run is, in [0, 1) (several times a second at most). */
export interface RunProgressDetail<R extends string = string> {
  run: R;
  fraction: number;
}
/** `ekf-run-done`: the run finished; its result (also in the element's `<run>Result`). */
export type RunDoneDetail<Runs = Record<string, unknown>> = {
  [R in Keys<Runs>]: { run: R; result: Runs[R]; seconds: number; pool?: PoolStats };
}[Keys<Runs>];
/** How a run on a pool of workers went (`ekf-run-done`'s `detail.pool`, for every run but
 * the scaling meter's measurement and the real-data replay): the workers it used and
 * where its time went. */
export interface PoolStats {
  /** Workers the run used. */
  workers: number;
  /** Wall time from the start to the result, s. */
  seconds: number;
  /** From the start until the first cell began in a worker (the page's instance and
   * merges, the workers and theirs), s. */
  setupSeconds: number;
  /** The page's own thread in the pool's handlers (merging, handing out, the widget's
   * drawing of partial results), s. */
  mainSeconds: number;
  /** Every cell's time in its worker, summed, s. */
  cellSeconds: number;
  /** The longest cell, s. */
  longestCellSeconds: number;
  /** Cells run. */
  cells: number;
}

/** `ekf-run-stop`: the run ended before it finished (Stop, a new run, or the element left the page). */
export interface RunStopDetail<R extends string = string> {
  run: R;
  reason: string;
}
/** `ekf-lap`: play crossed a lap's end (replays to a step say nothing). */
export interface LapDetail<Readouts = unknown> {
  lap: number;
  step: number;
  readouts: Readouts;
}
/** What failed: `file` the page was opened from disk; `wasm` the WebAssembly module did
 * not load; `worker` a background computation died; `data` a data file is missing or
 * malformed; `lab` the filter refused a step while running. */
export type FaultKind = 'file' | 'wasm' | 'worker' | 'data' | 'lab';

/** `ekf-fault`: the widget shows a fault, in the words shown. `run` names the run that
 * failed when only that run's section shows it (the rest of the widget works on). */
export interface FaultDetail {
  kind: FaultKind;
  what: string;
  todo: string;
  detail: string;
  run?: string;
}
