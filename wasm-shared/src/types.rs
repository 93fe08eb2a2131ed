//! The TypeScript shapes both modules' `.d.ts` hold (the filter's events, the world, the
//! poisoned web's config, the spread over seeds), and the opaque JS types that carry every
//! shape's name into the generated signatures.

use wasm_bindgen::prelude::*;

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
