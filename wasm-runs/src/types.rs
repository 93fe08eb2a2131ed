//! The TypeScript shapes of the runs module's own plain objects, written into its `.d.ts`
//! (the shapes both modules share are in [`ekf_slam_wasm_shared::types`]).

use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TS_RUN_TYPES: &'static str = r#"
export interface SeedPoolConfig extends WorldConfig {
  /** The pool runs seeds firstSeed, firstSeed + 1, … (non-negative integers below 2⁵³).
   *  @default 1 */
  firstSeed?: number;
  /** How many seeds, 1 … 1000.
   *  @default 20 */
  seeds?: number;
  /** Laps each run drives, 1 … 10; every lap's end is recorded.
   *  @default 2 */
  laps?: number;
}

/** A filter's claim about its map and its actual error. */
export interface ClaimAndError {
  /** RMS over landmarks and coordinates of the marginal σ, m. */
  claimedSigmaM: number;
  /** RMS of the map's error against the true beacons, m. */
  mapRmseM: number;
  /** mapRmseM / claimedSigmaM: about 1 for an honest filter. */
  ratio: number;
}

/** One seed at the end of one lap. */
export interface SeedLap {
  /** 1 for the first lap. */
  lap: number;
  /** Frames driven: lap × stepsPerLap. */
  step: number;
  honest: ClaimAndError;
  /** The diagonal-only ablation. */
  ablated: ClaimAndError;
}

export interface SeedRecord {
  seed: number;
  /** One entry per lap. */
  laps: SeedLap[];
}

/** The finished seeds pooled at one lap's end: claim and error each the RMS over the seeds (the figure table's F1
 *  pooling), and their ratio. */
export interface PooledLap {
  lap: number;
  seeds: number;
  honest: ClaimAndError;
  ablated: ClaimAndError;
}

export interface SeedPoolResult {
  /** Frames of one lap: the loop lab's lap ends are multiples of it. */
  stepsPerLap: number;
  laps: number;
  seedsTotal: number;
  /** Every finished seed, in order. */
  perSeed: SeedRecord[];
  /** One entry per lap, over the finished seeds (empty before the first). */
  pooled: PooledLap[];
}

export interface LoopLengthSweepConfig extends WorldConfig {
  /** The loop lengths fromM, fromM + stepM, … up to toM, m (the world's straightLengthM is replaced by each).
   *  @default 2 */
  fromM?: number;
  /** @default 30 */
  toM?: number;
  /** @default 2 */
  stepM?: number;
  /** M, runs per batch.
   *  @default 40 */
  runs?: number;
  /** Laps each run drives.
   *  @default 2 */
  laps?: number;
  /** Batches per loop length, 1 … 100; batch b (from 0) uses base seed firstSeed + b.
   *  @default 9 */
  batches?: number;
  /** @default 1 */
  firstSeed?: number;
  /** @default 'standard' */
  linearization?: 'standard' | 'firstEstimates' | 'rightInvariant';
  /** 'never': every batch at every length. 'perBatch': each batch stops at its first leaving length.
   *  'medianAbove': the sweep ends after the first length whose median last-third mean is above the band.
   *  @default 'never' */
  stop?: 'never' | 'perBatch' | 'medianAbove';
}

/** One loop length over the batches run there. */
export interface LoopLengthPoint {
  loopLengthM: number;
  /** Time steps of every run. */
  steps: number;
  /** The base seeds of the batches run here. */
  seeds: number[];
  /** Per batch: the mean NEES's mean over the last third. */
  lastThirdMean: Spread;
  /** Per batch: the fraction of steps whose mean lies inside the band. */
  insideFraction: Spread;
  /** Batches whose mean stays out (every step of the last third outside the band). */
  staysOut: number;
  staysOutFraction: number;
}

export interface LoopLengthSweepResult {
  /** [lo, hi], the 95 % band of the M-run mean. */
  band: [number, number];
  runs: number;
  laps: number;
  batches: number;
  /** Every finished loop length, in order. */
  points: LoopLengthPoint[];
  /** Per batch: the shortest finished loop at which it stays out; undefined while it has not. */
  shortestByBatch: (number | undefined)[];
  /** The F4 rule's answer: the median over batches of shortestByBatch (a batch that never stayed out counting as
   *  longest); absent until the sweep is done, or if the median batch never stayed out. */
  shortestLeavingLoopM?: number;
  /** The shortest finished loop whose median last-third mean lies above the band (the curve's reading). */
  medianLeavingLoopM?: number;
}

/** The base of an association sweep: a poisoned web's config without the fields the sweep sets. */
export type GateSweepBase = Omit<PoisonedWebConfig, 'seed' | 'gate'>;
export type ClutterSweepBase = Omit<PoisonedWebConfig, 'seed' | 'clutterRate' | 'provisional'>;

export interface GateSweepConfig {
  /** Every run's config but its seed and gate; its defaults are the chapter's web *without clutter*
   *  (clutterRate 0), as exercise 6 asks. */
  base?: GateSweepBase;
  /** γ_gate values (χ²(2)), in the order run and reported.
   *  @default [3, 4, 5, 5.99, 7, 8, 9.21, 11, 13, 16, 20] */
  gates?: number[];
  /** Seeds per gate, 1 … 1000.
   *  @default 20 */
  seeds?: number;
  /** @default 1 */
  firstSeed?: number;
  /** Laps each run drives; the counts are read after the last frame.
   *  @default 3 */
  laps?: number;
}

/** One gate over every seed. The counts are the poisoned web's (see `PoisonedSnapshot`): a duplicate is never a
 *  false landmark. */
export interface GatePoint {
  gate: number;
  duplicates: Spread;
  /** Wrong associations during the laps. */
  wrong: Spread;
  falseLandmarks: Spread;
}

export interface GateSweepResult {
  seeds: number;
  laps: number;
  /** Frames each run drives. */
  steps: number;
  /** Every finished gate, in the config's order. */
  points: GatePoint[];
}

export interface ClutterSweepConfig {
  /** Every run's config but its seed, clutter rate and provisional list; defaults: the chapter's web. */
  base?: ClutterSweepBase;
  /** Clutter rates, false detections per frame, in the order run and reported.
   *  @default [0, 0.25, 0.5, 1, 1.5, 2, 3, 4, 6, 8, 10, 12, 14, 16] */
  rates?: number[];
  /** Seeds per rate and list setting, 1 … 1000.
   *  @default 10 */
  seeds?: number;
  /** @default 1 */
  firstSeed?: number;
  /** Frames each run drives.
   *  @default 500 */
  steps?: number;
  /** End the sweep after the first rate at which the list stops helping (the costly high rates beyond it are not run).
   *  @default true */
  stopWhenListStopsHelping?: boolean;
}

/** One clutter rate over every seed: false landmarks after the run. */
export interface ClutterPoint {
  clutterRate: number;
  /** With the provisional list. */
  with: Spread;
  /** Without it. */
  without: Spread;
  /** without.mean / with.mean (Infinity when only the list-less filter keeps some, NaN when neither does). */
  reduction: number;
}

export interface ClutterSweepResult {
  seeds: number;
  steps: number;
  /** Every finished rate, in the config's order (up to the stop). */
  points: ClutterPoint[];
  /** The rule: the list stops helping at the first finished rate above 0 where the mean without it is below
   *  helpsFactor × the mean with it (the list no longer halves the false landmarks). Absent while no rate does. */
  listStopsHelpingAt?: number;
  /** At every finished rate above 0 the list leaves fewer false landmarks (mean over seeds) than no list. */
  withBelowWithout: boolean;
  /** The rule's factor, 2. */
  helpsFactor: number;
}

export interface FigureTableConfig {
  /** A smaller Monte Carlo (5 batches for F4 and F7, 3 for their sweeps, 10 seeds for F5, 3 for its clutter sweep;
   *  F1–F3 and F6 as in the README): its rows say `quick` and are not the README's numbers.
   *  @default false */
  quick?: boolean;
}

/** One row of the figure table, as the README prints it. */
export interface FigureRow {
  /** 'F1' … 'F7'. */
  figure: string;
  quantity: string;
  /** The chapter's value or claim. */
  chapter: string;
  /** Our value, as the table prints it. */
  ours: string;
  /** The pass criterion, as the table prints it. */
  target: string;
  pass: boolean;
  /** Computed at the quick setting, not the README's sizes. */
  quick: boolean;
}

"#;

#[wasm_bindgen(typescript_custom_section)]
const TS_UTIAS_TYPES: &'static str = r#"
/** What a UTIAS reading's barcode stands for: a landmark's subject number, or another robot (real clutter). */
export interface UtiasSubject {
  subject: number;
  /** True for another robot (subjects 1–5), false for a landmark (6–20). */
  robot: boolean;
}

/** One filter landmark of the real-data replay. */
export interface UtiasLandmark {
  /** The filter's id (the subject number with known correspondences). */
  id: number;
  x: number;
  y: number;
  /** Σ_jj as [xx, xy, yy]. */
  covariance: [number, number, number];
  /** The majority subject of the readings that made and updated it; absent before any. */
  identity?: UtiasSubject;
}

/** The fate of one reading of the last frame. */
export interface UtiasOutcome {
  /** The reading's true subject (the truth, which the unknown-correspondence filter does not read). */
  truth: UtiasSubject;
  event: SlamEvent;
}

/** The replay after a `step`: everything `<ekf-real-data>` draws. */
export interface UtiasSnapshot {
  /** Seconds since the run's start. */
  t: number;
  eventsDone: number;
  done: boolean;
  /** The motion-capture pose at `t` (interpolated); absent outside its span. */
  truePose?: [number, number, number];
  estimatedPose: [number, number, number];
  /** Σxx as [xx, xy, xθ, yy, yθ, θθ]. */
  poseCovariance: [number, number, number, number, number, number];
  /** Odometry alone, integrated from the same start. */
  deadReckoning: [number, number, number];
  landmarks: UtiasLandmark[];
  /** The fates of the last frame's readings (empty after a command step). */
  lastFrame: UtiasOutcome[];
}

/** The replay's scores so far against the ground truth. */
export interface UtiasSummary {
  mode: 'known' | 'unknown';
  /** Instants scored: every event (command change and frame) inside the ground truth. */
  instants: number;
  frames: number;
  poseRmseM: number;
  deadReckoningRmseM: number;
  /** Over the filter landmarks that own a true landmark. */
  landmarkRmseM: number;
  landmarksMapped: number;
  landmarksInFilter: number;
  meanNees: number;
  neesInsideFraction: number;
  /** Correct matches / all matches (a match is correct when the reading's true subject is the matched landmark's identity). */
  precision: number;
  /** Correct matches of landmark readings / readings of landmarks. */
  recall: number;
  /** Filter landmarks alive whose majority subject is another robot. */
  robotLandmarksSurviving: number;
  /** Filter landmarks alive whose majority subject is a landmark another filter landmark owns. */
  duplicates: number;
}
"#;
