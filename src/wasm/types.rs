//! The TypeScript shapes of the plain objects that cross the boundary, written into the
//! package's `.d.ts`, and the opaque Rust handles that carry their type names.

use wasm_bindgen::prelude::*;

#[cfg(feature = "filter")]
#[wasm_bindgen(typescript_custom_section)]
const TS_FILTER_TYPES: &'static str = r#"
/** The filter's config: one flat object, every field optional, `@default` the chapter's lab. */
export interface SlamConfig {
  /** Along-track odometry standard deviation per metre travelled, m/m.
   *  @default 0.02 */
  alongTrack?: number;
  /** Cross-track odometry standard deviation per metre travelled, m/m.
   *  @default 0.01 */
  crossTrack?: number;
  /** Heading standard deviation per metre travelled, rad/m.
   *  @default 0.08 */
  headingPerMetre?: number;
  /** Heading standard deviation per radian turned, rad/rad.
   *  @default 0.02 */
  headingPerRadian?: number;
  /** Range standard deviation σ_r, m; at least 1e-6.
   *  @default 0.1 */
  sigmaR?: number;
  /** Bearing standard deviation σ_φ, rad; at least 1e-6.
   *  @default 0.05 */
  sigmaPhi?: number;
  /** Sensor range limit, m (for which landmarks count as expected in view; a longer range is still accepted up to `maxMeasurementRange`).
   *  @default 3 */
  maxRange?: number;
  /** Full field of view centred on the heading, rad, in (0, 2π].
   *  @default Math.PI */
  fieldOfView?: number;
  /** Probability whose χ²(2) quantile is the gate γ_gate (see the `gate` getter).
   *  @default 0.99 */
  gateProbability?: number;
  /** Probability whose χ²(2) quantile is χ²_new, the new-landmark threshold (see `newThreshold`).
   *  @default 0.999 */
  newProbability?: number;
  /** Ranking of gated hypotheses: π_k ('mahalanobis') or π_k + log det S_k ('likelihood').
   *  @default 'likelihood' */
  metric?: 'mahalanobis' | 'likelihood';
  /** Hold unmatched features on a provisional list before birth.
   *  @default true */
  provisional?: boolean;
  /** Consistent sightings that promote a candidate to a landmark.
   *  @default 3 */
  promoteAfter?: number;
  /** Frames within which a candidate must collect them.
   *  @default 10 */
  candidateWindow?: number;
  /** Existence log-odds of a newborn landmark.
   *  @default 1 */
  existenceInitial?: number;
  /** Added to the log-odds on a match.
   *  @default 0.5 */
  existenceHit?: number;
  /** Subtracted when expected in view and missed.
   *  @default 0.4 */
  existenceMiss?: number;
  /** Cap of the log-odds.
   *  @default 3 */
  existenceMax?: number;
  /** Below this a landmark is retired.
   *  @default -1 */
  existenceFloor?: number;
  /** "Expected in view" only this far inside maxRange, m.
   *  @default 0.3 */
  viewMarginRange?: number;
  /** …and this far inside the field of view's edges, rad.
   *  @default 0.15 */
  viewMarginAngle?: number;
  /** μ₀'s pose [x, y, θ].
   *  @default [0, 0, 0] */
  initialPose?: [number, number, number] | number[];
  /** Σxx,0, 3 × 3 row-major, exactly symmetric and positive semi-definite; its variances at most maxPosition² (x, y) and π² (θ).
   *  @default [0.05 ** 2, 0, 0, 0, 0.05 ** 2, 0, 0, 0, 0.02 ** 2] */
  initialCovariance?: number[];
  /** Hard cap on the number of landmarks: a frame naming new ids beyond it throws; a bare
   *  feature that would be born beyond it gets a `mapFull` event.
   *  @default 2000 */
  maxLandmarks?: number;
  /** Largest accepted dt, s.
   *  @default 10 */
  maxDt?: number;
  /** Largest plausible speed |v|, m/s: `predict` throws, naming v and this limit, for a faster control
   *  (a unit error or garbage; the chapter's robot drives at about 1 m/s, the UTIAS robot at most 0.09 m/s).
   *  @default 50 */
  maxSpeed?: number;
  /** Largest plausible turn rate |ω|, rad/s: `predict` throws, naming ω and this limit, for a faster turn
   *  (degrees per second, or 1e9; the chapter's robot turns at about 0.5 rad/s, the UTIAS robot at most 0.57 rad/s).
   *  @default 50 */
  maxTurnRate?: number;
  /** Largest plausible measured range, m, at least maxRange: `observe` throws for a feature with a longer range
   *  (it is not clamped; the UTIAS run's longest range is 8.1 m).
   *  @default 1000 */
  maxMeasurementRange?: number;
  /** Largest plausible |x| and |y| of every position the filter holds, m: the initial pose must lie within it,
   *  `predict` throws for a step that would leave it and `observe` for a feature that would create a landmark
   *  beyond it; an observation whose correction would move a position beyond it is rejected (nis Infinity).
   *  @default 100000 */
  maxPosition?: number;
  /** Where the models are linearized: at the current estimate ('standard'), first-estimates
   *  Jacobians ('firstEstimates'), or the right-invariant EKF ('rightInvariant').
   *  @default 'standard' */
  linearization?: 'standard' | 'firstEstimates' | 'rightInvariant';
  /** One observation after another, or all matched observations of a frame in one stacked update.
   *  @default 'sequential' */
  updateMode?: 'sequential' | 'joint';
  /** How a frame's bare features are paired with the map. 'individual': the chapter's maximum
   *  likelihood, each feature on its own (gated by gateProbability, ranked by `metric`), one after
   *  another. 'jcbb': joint compatibility branch and bound (Neira & Tardós 2001): all of the frame's
   *  bare features at once, at the frame's prior, by the hypothesis with the most pairings whose
   *  stacked innovation — with its full covariance, cross terms through the shared pose and the
   *  landmarks' correlations — lies inside the χ²(2k) gate at gateProbability, and among those the
   *  smallest joint distance (+ log det S with metric 'likelihood'); each landmark takes at most one
   *  feature. Features it leaves unpaired are rejected or go to the provisional list exactly as a
   *  feature that gated to nothing. Both update modes and all linearizations work with either.
   *  @default 'individual' */
  association?: 'individual' | 'jcbb';
  /** 'jcbb' only: the most search nodes one frame may explore (a positive integer). A frame that
   *  reaches it keeps the best jointly compatible hypothesis found so far, associates its other bare
   *  features individually, and reports an `associationCapped` event.
   *  @default 10000 */
  jcbbMaxNodes?: number;
}

/** One detected feature: range r (m) and bearing phi (rad, from the heading); id for a known correspondence. */
export interface Feature {
  r: number;
  phi: number;
  /** A landmark id (non-negative integer). Omit it and the filter associates. */
  id?: number;
}

/** The innovation of a hypothetical observation (r, φ) of one landmark, as the update would compute it. */
export interface Innovation {
  /** ν = z − ẑ: [range m, bearing rad], the bearing wrapped to (−π, π]. */
  nu: [number, number];
  /** S = HΣHᵀ + Q, 2 × 2 row-major: [S_rr, S_rφ, S_φr, S_φφ]. */
  s: [number, number, number, number];
  /** νᵀS⁻¹ν, the Mahalanobis distance the gates compare (the `nis` of a `matched` event). */
  nis: number;
}

/** The result of `checkCovariance()`: whether Σ (as stored) is a covariance within the stated tolerance —
 *  finite, variances ≥ 0, rows without variance zero, and the correlation matrix R = D^(-1/2) Σ D^(-1/2)
 *  with λ_min(R) ≥ −tolerance (a Cholesky factorization of R + tolerance·I). */
export type CovarianceCheck =
  | { ok: true; tolerance: number }
  | {
      ok: false;
      tolerance: number;
      /** Which condition failed first: 'length', 'nonFinite', 'negativeVariance', 'zeroVarianceCovaries' or 'indefinite'. */
      kind: 'length' | 'nonFinite' | 'negativeVariance' | 'zeroVarianceCovaries' | 'indefinite';
      /** The first failing row of Σ. */
      row: number;
      /** What is wrong, in words ("row 17: the correlation matrix has an eigenvalue below −1e-9 …"). */
      message: string;
    };

/** A provisional landmark on the shadow map. */
export interface CandidateInfo {
  id: number;
  /** World position [x, y]. */
  position: [number, number];
  /** 2 × 2 covariance, row-major. */
  covariance: [number, number, number, number];
  sightings: number;
  firstFrame: number;
  lastFrame: number;
}
"#;

// The filter's events, the world's config and drawing, the poisoned web's config and the
// spread over seeds: in both modules' `.d.ts`, since the labs and the runs take and
// return them alike.
#[wasm_bindgen(typescript_custom_section)]
const TS_WORLD_TYPES: &'static str = r#"
/** What became of one feature, or of one landmark at the end of a frame. */
export type SlamEvent =
  /** The feature updated landmark `landmark` (an id); nis = νᵀS⁻¹ν. */
  | { kind: 'matched'; landmark: number; nis: number }
  /** The feature created landmark `landmark`. */
  | { kind: 'born'; landmark: number }
  /** The feature went to (or re-sighted) provisional candidate `candidate`. */
  | { kind: 'candidate'; candidate: number }
  /** The feature fell between γ_gate and χ²_new (nis is its smallest Mahalanobis distance to the map), or its
   *  update could not be made and changed nothing (nis Infinity): S stopped being positive definite within the
   *  frame, Σ is too ill-conditioned for the correction to keep it a covariance, or the correction would move a
   *  position beyond maxPosition. */
  | { kind: 'rejected'; nis: number }
  /** Landmark `landmark`'s existence log-odds sank below the floor; it was deleted. */
  | { kind: 'retired'; landmark: number }
  /** The feature would have created a landmark, but the map holds `maxLandmarks`; it was discarded. */
  | { kind: 'mapFull' }
  /** No feature's event: with association 'jcbb', the frame's search reached `jcbbMaxNodes` (`nodes`).
   *  Its best jointly compatible hypothesis (`kept` pairings) was kept and the frame's other bare
   *  features were associated individually. It follows the features' events and precedes the
   *  frame's `retired` events, so event i is still feature i's. */
  | { kind: 'associationCapped'; nodes: number; kept: number };

/** The simulated world every lab but the scaling meter drives in. Every field is optional;
 *  the defaults are the chapter's apartment (read them back with a lab's `world()`).
 *  Noise and sensor fields are shared by the simulator and the filter ("rigged in the filter's favour"). */
export interface WorldConfig {
  /** Beacon positions [[x, y], …], m; beacon j is landmark id j. */
  beacons?: [number, number][];
  /** Length of each of the stadium's two straights, m: the loop length. */
  straightLengthM?: number;
  /** Radius of the two half turns, m. */
  turnRadiusM?: number;
  /** Commanded forward speed, m/s. */
  speed?: number;
  /** Time step, s. */
  dt?: number;
  /** Pure-pursuit look-ahead along the path, m. */
  lookaheadM?: number;
  alongTrack?: number;
  crossTrack?: number;
  headingPerMetre?: number;
  headingPerRadian?: number;
  sigmaR?: number;
  sigmaPhi?: number;
  maxRange?: number;
  fieldOfView?: number;
  /** Expected false detections per frame (Poisson). */
  clutterRate?: number;
  /** Probability that a beacon in view is detected. */
  detectionProbability?: number;
  /** σ₀ = [σx, σy, σθ] of the prior the true start pose is drawn from (and the filter's Σxx,0). */
  initialSigma?: [number, number, number];
}

export interface PoisonedWebConfig extends WorldConfig {
  seed?: number;
  /** γ_gate as a χ²(2) value. */
  gate?: number;
  /** χ²_new = newOverGate × γ_gate. */
  newOverGate?: number;
  /** Hold unmatched features on the provisional list before birth. */
  provisional?: boolean;
  metric?: 'mahalanobis' | 'likelihood';
  /** The filter's association: the chapter's individual ML, or joint compatibility (see `SlamConfig.association`).
   *  @default 'individual' */
  association?: 'individual' | 'jcbb';
}

/** A statistic over seeds or batches: mean, quartiles (order statistics at (n − 1)/4 and 3(n − 1)/4,
 *  interpolated), extremes, and every value in seed (or batch) order. */
export interface Spread {
  mean: number;
  min: number;
  q1: number;
  median: number;
  q3: number;
  max: number;
  values: number[];
}

/** An axis-aligned box in the world frame, m. */
export interface Bounds {
  xmin: number;
  xmax: number;
  ymin: number;
  ymax: number;
}

/** The world a lab drives in, for drawing. */
export interface World {
  /** Beacon positions [[x, y], …], m; beacon j is landmark id j with known correspondences. */
  beacons: [number, number][];
  /** Length of each straight, m: the loop length. */
  straightLengthM: number;
  /** Radius of the two half turns, m. */
  turnRadiusM: number;
  /** Length of one lap, m. */
  perimeterM: number;
  /** Frames one lap takes at the commanded speed (rounded up). */
  stepsPerLap: number;
  /** Time step, s. */
  dt: number;
  /** Sensor range limit, m. */
  maxRange: number;
  /** Full field of view centred on the heading, rad. */
  fieldOfView: number;
  /** The lap as the simulator's controller follows it: a closed polyline [[x, y], …] (m) from the
   *  start point (0, 0), counter-clockwise, back to it. Exact on the straights; each half turn in
   *  32 chords through points of the path. */
  lapPath: [number, number][];
  /** The smallest box holding the whole lap and every beacon (no margin). */
  bounds: Bounds;
}
"#;

#[cfg(feature = "filter")]
#[wasm_bindgen(typescript_custom_section)]
const TS_LAB_TYPES: &'static str = r#"
export interface LoopLabConfig extends WorldConfig {
  /** Seed of the world's noise (a non-negative integer below 2⁵³). */
  seed?: number;
  /** The ablation: cut every off-diagonal block of Σ after every observation update. */
  diagonalOnly?: boolean;
}

export interface NeesLabConfig extends WorldConfig {
  /** Run i uses a seed derived from this one. */
  seed?: number;
  /** M, the number of Monte-Carlo runs. */
  runs?: number;
  /** Laps each run drives. */
  laps?: number;
  /** Probability of the acceptance bands. */
  probability?: number;
  /** Where every run's filter linearizes: the textbook EKF, first-estimates Jacobians or the right-invariant EKF. */
  linearization?: 'standard' | 'firstEstimates' | 'rightInvariant';
}

export interface ScalingMeterConfig {
  /** The schedule of N that `step()` walks through. */
  landmarkCounts?: number[];
  /** Observation updates timed per point (their mean is reported). */
  updatesPerPoint?: number;
  seed?: number;
}

/** One detection of the last frame: range, bearing and the true beacon (absent for clutter). */
export interface Detection {
  r: number;
  phi: number;
  beacon?: number;
}

export interface LoopSnapshot {
  /** Frames done. */
  step: number;
  /** Laps done along the path (fractional). */
  laps: number;
  truePose: [number, number, number];
  /** μx. */
  pose: [number, number, number];
  /** Σxx, 3 × 3 row-major. */
  poseCovariance: number[];
  /** √((σx² + σy²)/2), m. */
  poseSigmaM: number;
  headingSigmaRad: number;
  /** RMS over landmarks and coordinates of the marginal σ, m. */
  claimedMapSigmaM: number;
  /** RMS over landmarks and coordinates of the map's error against the truth, m. */
  mapRmseM: number;
  landmarkCount: number;
  /** Pose NEES against the true pose (NaN if Σxx is not positive definite). */
  nees: number;
  entriesTouched: number;
  /** Consecutive frames, up to this one, without a detection. */
  blindSteps: number;
  /** Frames whose observations the filter refused (its state was left unchanged). */
  rejectedFrames: number;
  /** The last frame's detections. */
  detections: Detection[];
  /** The filter's events over every frame of this call, in order. */
  events: SlamEvent[];
}

export interface NeesSnapshot {
  /** Time steps completed by every run. */
  stepsDone: number;
  stepsPerRun: number;
  /** Run-steps done over run-steps in total, in [0, 1]. */
  progress: number;
  /** Mean NEES over the runs at the last completed step (NaN before the first). */
  meanNees: number;
  /** Run 0's NEES at its last step (NaN before the first). */
  singleNees: number;
  /** [lo, hi], the acceptance band of the M-run mean. */
  band: [number, number];
  /** [lo, hi], the acceptance band of a single run. */
  singleBand: [number, number];
  /** Fraction of completed steps whose mean lies inside `band`. */
  insideFraction: number;
  /** Mean of the mean NEES over every completed step (NaN before the first). */
  overallMean: number;
  /** Mean of the mean NEES over the last third of the completed steps: the last ⌊n/3⌋ (NaN under three). */
  lastThirdMean: number;
  /** The mean *leaves the band and stays out* (the figure table's F4 rule): every step of the last third lies
   *  outside `band` (false under three steps). Read it once the lab is done. */
  staysOut: boolean;
  /** The last step (numbered from 1) whose mean lies inside `band`; absent if none did. When `staysOut`, it
   *  comes before the last third. */
  lastInsideStep?: number;
  /** Fraction of run 1's steps whose NEES lies inside `singleBand`. */
  singleInsideFraction: number;
  /** Fraction of run 1's steps whose NEES lies inside the M-run `band` (what one trace shows against it). */
  singleInsideMeanBand: number;
  /** The fewest runs whose band is at most half as wide as `band` (`NeesLab.runsForBandFraction`). */
  runsForHalfBand: number;
}

export interface ScalingPoint {
  landmarks: number;
  /** 3 + 2N. */
  dim: number;
  /** Σ entries one observation update wrote: dim². */
  entriesPerUpdate: number;
  /** Σ entries one prediction wrote. */
  entriesPerPrediction: number;
  /** Mean wall time of one observation update, ms, by the clock given. */
  msPerUpdate: number;
  updates: number;
  /** Bytes of Σ's packed storage. */
  covarianceBytes: number;
}

/** The meter's projection: ms ≈ c0 + c1 N + c2 N², the log-log slope of time against N, and
 * the points it rests on — past the last cache knee, if the cost per Σ entry stepped up
 * (then c0 + c1 N + c2 N² = c (3 + 2N)²), else every point. */
export interface ScalingFit {
  c0: number;
  c1: number;
  c2: number;
  /** Slope of ln ms against ln N over the points the fit rests on. */
  exponent: number;
  /** How many points the fit rests on. */
  points: number;
  /** The smallest N among them: the fit rests on every point with N ≥ this. */
  fromLandmarks: number;
  /** The N at which the cost per Σ entry stepped up for the last time (= fromLandmarks); absent without a knee. */
  knee?: number;
}

/** A filter event labelled by the truth: `beacon` behind it (absent for clutter), `wrong` if it misassociated. */
export type WebEvent = SlamEvent & { beacon?: number; wrong: boolean };

export interface PoisonedSnapshot {
  step: number;
  laps: number;
  truePose: [number, number, number];
  pose: [number, number, number];
  /** γ_gate. */
  gate: number;
  /** χ²_new. */
  newThreshold: number;
  landmarkCount: number;
  candidateCount: number;
  /** Duplicates: landmarks that are not false (some beacon lies within 3σ of the marginal) beyond the
   *  first such landmark, by slot, whose nearest beacon is the same. A false landmark is never a duplicate. */
  duplicates: number;
  /** False landmarks: no true beacon within 3σ of the landmark's marginal, (m − b)ᵀ Σ_jj⁻¹ (m − b) > 9 for
   *  every beacon b — whatever it was born from (a beacon's landmark that drifted away counts; at a small
   *  gate some appear without any clutter). */
  falseLandmarks: number;
  wrongAssociations: number;
  retirements: number;
  births: number;
  matches: number;
  rejections: number;
  rejectedFrames: number;
  detections: Detection[];
  events: WebEvent[];
}

export interface LandmarkStatus {
  id: number;
  /** The beacon whose detection gave it birth (absent: clutter). */
  origin?: number;
  /** The beacon nearest its estimate. */
  nearestBeacon?: number;
  /** Not false, and not the first landmark that is not false (by slot) whose nearest beacon is `nearestBeacon`. */
  duplicate: boolean;
  /** No true beacon within 3σ of its marginal (see `PoisonedSnapshot.falseLandmarks`). */
  falseLandmark: boolean;
  /** Existence log-odds. */
  existence: number;
}

/** A number the chapter prints, and the range ours must land in: lo ≤ x ≤ hi (hi Infinity: no upper bound). */
export interface PrintedNumber {
  chapter: number;
  lo: number;
  hi: number;
  /** Decimals the figure table prints the bounds with. */
  digits: number;
}

/** A filter's claimed map σ (m), map RMSE (m) and their ratio, as the chapter prints them. */
export interface PrintedClaim {
  claimedSigmaM: PrintedNumber;
  mapRmseM: PrintedNumber;
  ratio: PrintedNumber;
}

/** What the chapter prints about one lap of the loop lab (`chapterNumbers()`): the figure table's F1 targets. */
export interface ChapterNumbers {
  /** One lap, in frames ("after 400 steps"). */
  lapSteps: PrintedNumber;
  /** The full-covariance filter after one lap. */
  honest: PrintedClaim;
  /** The diagonal-only filter after one lap. */
  ablated: PrintedClaim;
}

/** The runs module's defaults that widgets show before they run anything (`runDefaults()`). */
export interface RunDefaults {
  /** `SeedPool`: how many seeds, and the laps each drives. */
  seedPool: { seeds: number; laps: number };
  /** `LoopLengthSweep`: runs per Monte Carlo, and batches at every loop length. */
  loopLengthSweep: { runs: number; batches: number };
}
"#;

#[cfg(feature = "runs")]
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

#[cfg(feature = "runs")]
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

// The opaque JS types of the arguments and results above: each carries its TypeScript
// name into the generated signatures.
#[wasm_bindgen]
extern "C" {
    /// A `SlamConfig` object from JS.
    #[wasm_bindgen(typescript_type = "SlamConfig")]
    pub type SlamConfigArg;
    /// A full `SlamConfig` returned to JS.
    #[wasm_bindgen(typescript_type = "Required<SlamConfig>")]
    pub type SlamConfigObject;
    /// A `Feature[]` (one frame) from JS.
    #[wasm_bindgen(typescript_type = "Feature[]")]
    pub type FeatureArray;
    /// A `SlamEvent[]` returned to JS.
    #[wasm_bindgen(typescript_type = "SlamEvent[]")]
    pub type EventArray;
    /// A `CandidateInfo[]` returned to JS.
    #[wasm_bindgen(typescript_type = "CandidateInfo[]")]
    pub type CandidateArray;
    /// An `Innovation` returned to JS.
    #[wasm_bindgen(typescript_type = "Innovation")]
    pub type InnovationObject;

    /// A `CovarianceCheck` returned to JS.
    #[wasm_bindgen(typescript_type = "CovarianceCheck")]
    pub type CovarianceCheckObject;

    /// A `LoopLabConfig` from JS.
    #[wasm_bindgen(typescript_type = "LoopLabConfig")]
    pub type LoopConfigArg;
    /// A `NeesLabConfig` from JS.
    #[wasm_bindgen(typescript_type = "NeesLabConfig")]
    pub type NeesConfigArg;
    /// A `ScalingMeterConfig` from JS.
    #[wasm_bindgen(typescript_type = "ScalingMeterConfig")]
    pub type ScalingConfigArg;
    /// A `PoisonedWebConfig` from JS.
    #[wasm_bindgen(typescript_type = "PoisonedWebConfig")]
    pub type PoisonedConfigArg;
    /// A `LoopSnapshot` returned to JS.
    #[wasm_bindgen(typescript_type = "LoopSnapshot")]
    pub type LoopSnapshotObject;
    /// A `NeesSnapshot` returned to JS.
    #[wasm_bindgen(typescript_type = "NeesSnapshot")]
    pub type NeesSnapshotObject;
    /// A `ScalingPoint` returned to JS.
    #[wasm_bindgen(typescript_type = "ScalingPoint")]
    pub type ScalingPointObject;
    /// A `ScalingPoint[]`, to or from JS.
    #[wasm_bindgen(typescript_type = "ScalingPoint[]")]
    pub type ScalingPointArray;
    /// A `ScalingFit`, to or from JS.
    #[wasm_bindgen(typescript_type = "ScalingFit")]
    pub type ScalingFitObject;
    /// A `PoisonedSnapshot` returned to JS.
    #[wasm_bindgen(typescript_type = "PoisonedSnapshot")]
    pub type PoisonedSnapshotObject;
    /// A `LandmarkStatus[]` returned to JS.
    #[wasm_bindgen(typescript_type = "LandmarkStatus[]")]
    pub type LandmarkStatusArray;
    /// A `World` returned to JS.
    #[wasm_bindgen(typescript_type = "World")]
    pub type WorldObject;
    /// `RunDefaults` returned to JS.
    #[wasm_bindgen(typescript_type = "RunDefaults")]
    pub type RunDefaultsObject;
    /// `ChapterNumbers` returned to JS.
    #[wasm_bindgen(typescript_type = "ChapterNumbers")]
    pub type ChapterNumbersObject;

    /// A `SeedPoolConfig` from JS.
    #[wasm_bindgen(typescript_type = "SeedPoolConfig")]
    pub type SeedPoolConfigArg;
    /// A `SeedPoolResult` returned to JS.
    #[wasm_bindgen(typescript_type = "SeedPoolResult")]
    pub type SeedPoolResultObject;
    /// A `LoopLengthSweepConfig` from JS.
    #[wasm_bindgen(typescript_type = "LoopLengthSweepConfig")]
    pub type LoopLengthSweepConfigArg;
    /// A `LoopLengthSweepResult` returned to JS.
    #[wasm_bindgen(typescript_type = "LoopLengthSweepResult")]
    pub type LoopLengthSweepResultObject;
    /// A `GateSweepConfig` from JS.
    #[wasm_bindgen(typescript_type = "GateSweepConfig")]
    pub type GateSweepConfigArg;
    /// A `GateSweepResult` returned to JS.
    #[wasm_bindgen(typescript_type = "GateSweepResult")]
    pub type GateSweepResultObject;
    /// A `ClutterSweepConfig` from JS.
    #[wasm_bindgen(typescript_type = "ClutterSweepConfig")]
    pub type ClutterSweepConfigArg;
    /// A `ClutterSweepResult` returned to JS.
    #[wasm_bindgen(typescript_type = "ClutterSweepResult")]
    pub type ClutterSweepResultObject;
    /// A `FigureTableConfig` from JS.
    #[wasm_bindgen(typescript_type = "FigureTableConfig")]
    pub type FigureTableConfigArg;
    /// A `FigureRow[]` returned to JS.
    #[wasm_bindgen(typescript_type = "FigureRow[]")]
    pub type FigureRowArray;

    /// A `UtiasSnapshot` returned to JS.
    #[wasm_bindgen(typescript_type = "UtiasSnapshot")]
    pub type UtiasSnapshotObject;
    /// A `UtiasSummary` returned to JS.
    #[wasm_bindgen(typescript_type = "UtiasSummary")]
    pub type UtiasSummaryObject;
}
