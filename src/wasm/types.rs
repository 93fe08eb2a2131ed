//! The TypeScript shapes of the plain objects that cross the boundary, written into the
//! package's `.d.ts`, and the opaque Rust handles that carry their type names.

use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TS_FILTER_TYPES: &'static str = r#"
/** The filter's config: one flat object, every field optional (the default in brackets). */
export interface SlamConfig {
  /** Along-track odometry standard deviation per metre travelled, m/m [0.02]. */
  alongTrack?: number;
  /** Cross-track odometry standard deviation per metre travelled, m/m [0.01]. */
  crossTrack?: number;
  /** Heading standard deviation per metre travelled, rad/m [0.08]. */
  headingPerMetre?: number;
  /** Heading standard deviation per radian turned, rad/rad [0.02]. */
  headingPerRadian?: number;
  /** Range standard deviation σ_r, m [0.1]. */
  sigmaR?: number;
  /** Bearing standard deviation σ_φ, rad [0.05]. */
  sigmaPhi?: number;
  /** Sensor range limit, m [3]. */
  maxRange?: number;
  /** Full field of view centred on the heading, rad, in (0, 2π] [π]. */
  fieldOfView?: number;
  /** Probability whose χ²(2) quantile is the gate γ_gate [0.99 → 9.210]. */
  gateProbability?: number;
  /** Probability whose χ²(2) quantile is χ²_new, the new-landmark threshold [0.999 → 13.816]. */
  newProbability?: number;
  /** Ranking of gated hypotheses: π_k ('mahalanobis') or π_k + log det S_k ('likelihood') ['likelihood']. */
  metric?: 'mahalanobis' | 'likelihood';
  /** Hold unmatched features on a provisional list before birth [true]. */
  provisional?: boolean;
  /** Consistent sightings that promote a candidate to a landmark [3]. */
  promoteAfter?: number;
  /** Frames within which a candidate must collect them [10]. */
  candidateWindow?: number;
  /** Existence log-odds of a newborn landmark [1]. */
  existenceInitial?: number;
  /** Added to the log-odds on a match [0.5]. */
  existenceHit?: number;
  /** Subtracted when expected in view and missed [0.4]. */
  existenceMiss?: number;
  /** Cap of the log-odds [3]. */
  existenceMax?: number;
  /** Below this a landmark is retired [-1]. */
  existenceFloor?: number;
  /** "Expected in view" only this far inside maxRange, m [0.3]. */
  viewMarginRange?: number;
  /** …and this far inside the field of view's edges, rad [0.15]. */
  viewMarginAngle?: number;
  /** μ₀'s pose [x, y, θ] [[0, 0, 0]]. */
  initialPose?: [number, number, number] | number[];
  /** Σxx,0, 3 × 3 row-major, symmetric PSD [diag(0.05², 0.05², 0.02²)]. */
  initialCovariance?: number[];
  /** Hard cap on the number of landmarks [2000]. */
  maxLandmarks?: number;
  /** Largest accepted dt, s [10]. */
  maxDt?: number;
  /** Where the models are linearized: at the current estimate ('standard'), first-estimates
   *  Jacobians ('firstEstimates'), or the right-invariant EKF ('rightInvariant') ['standard']. */
  linearization?: 'standard' | 'firstEstimates' | 'rightInvariant';
  /** One observation after another, or all matched observations of a frame in one stacked update ['sequential']. */
  updateMode?: 'sequential' | 'joint';
}

/** One detected feature: range r (m) and bearing phi (rad, from the heading); id for a known correspondence. */
export interface Feature {
  r: number;
  phi: number;
  /** A landmark id (non-negative integer). Omit it and the filter associates. */
  id?: number;
}

/** What became of one feature, or of one landmark at the end of a frame. */
export type SlamEvent =
  /** The feature updated landmark `landmark` (an id); nis = νᵀS⁻¹ν. */
  | { kind: 'matched'; landmark: number; nis: number }
  /** The feature created landmark `landmark`. */
  | { kind: 'born'; landmark: number }
  /** The feature went to (or re-sighted) provisional candidate `candidate`. */
  | { kind: 'candidate'; candidate: number }
  /** The feature fell between γ_gate and χ²_new; nis is its smallest Mahalanobis distance to the map. */
  | { kind: 'rejected'; nis: number }
  /** Landmark `landmark`'s existence log-odds sank below the floor; it was deleted. */
  | { kind: 'retired'; landmark: number };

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

#[wasm_bindgen]
extern "C" {
    /// A `SlamConfig` object from JS.
    #[wasm_bindgen(typescript_type = "SlamConfig")]
    pub type SlamConfigArg;
    /// A full `SlamConfig` returned to JS.
    #[wasm_bindgen(typescript_type = "Required<SlamConfig>")]
    pub type SlamConfigObject;
    #[wasm_bindgen(typescript_type = "Feature[]")]
    pub type FeatureArray;
    #[wasm_bindgen(typescript_type = "SlamEvent[]")]
    pub type EventArray;
    #[wasm_bindgen(typescript_type = "CandidateInfo[]")]
    pub type CandidateArray;
}
