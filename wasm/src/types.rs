//! The TypeScript shapes of the main module's own plain objects, written into its `.d.ts`
//! (the shapes both modules share are in [`ekf_slam_wasm_shared::types`]).

use wasm_bindgen::prelude::*;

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
   *  (a unit error or garbage; the chapter's robot drives at 0.75 m/s, the UTIAS robot at most 0.09 m/s).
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

/** What the widgets show before they run anything (`runDefaults()`): the runs module's defaults and the chapter's gates. */
export interface RunDefaults {
  /** `SeedPool`: how many seeds, and the laps each drives. */
  seedPool: { seeds: number; laps: number };
  /** `LoopLengthSweep`: runs per Monte Carlo, and batches at every loop length. */
  loopLengthSweep: { runs: number; batches: number };
  /** The figure table's F5 pool: seeds per gate of a gate sweep whose numbers are the table's. */
  gateSweep: { seeds: number };
  /** The chapter's γ_gate as it prints it (the χ²(2) quantile of 0.99 to two decimals): the gate the poisoned web's widget starts at. */
  chapterGate: number;
  /** F5's gates, smallest first: exercise 6's and the chapter's. */
  gatePresets: number[];
}
"#;
