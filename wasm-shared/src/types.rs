//! The opaque JS types that carry every plain object's TypeScript name into the generated
//! signatures (each module's build script declares the shapes themselves, from the Rust
//! types: see `declarations`).

use wasm_bindgen::prelude::*;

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
    /// `ChapterNumbers` returned to JS.
    #[wasm_bindgen(typescript_type = "ChapterNumbers")]
    pub type ChapterNumbersObject;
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

    /// A `Share` (which cells a worker runs) from JS.
    #[wasm_bindgen(typescript_type = "Share")]
    pub type ShareArg;
    /// A `NeesMonteCarloPartial`, to or from JS.
    #[wasm_bindgen(typescript_type = "NeesMonteCarloPartial")]
    pub type NeesMonteCarloPartialObject;
    /// A `NeesMonteCarloResult` returned to JS.
    #[wasm_bindgen(typescript_type = "NeesMonteCarloResult")]
    pub type NeesMonteCarloResultObject;
    /// A `SeedPoolPartial`, to or from JS.
    #[wasm_bindgen(typescript_type = "SeedPoolPartial")]
    pub type SeedPoolPartialObject;
    /// A `LoopLengthSweepPartial`, to or from JS.
    #[wasm_bindgen(typescript_type = "LoopLengthSweepPartial")]
    pub type LoopLengthSweepPartialObject;
    /// A `GateSweepPartial`, to or from JS.
    #[wasm_bindgen(typescript_type = "GateSweepPartial")]
    pub type GateSweepPartialObject;
    /// A `ClutterSweepPartial`, to or from JS.
    #[wasm_bindgen(typescript_type = "ClutterSweepPartial")]
    pub type ClutterSweepPartialObject;
    /// A `FigureTablePartial`, to or from JS.
    #[wasm_bindgen(typescript_type = "FigureTablePartial")]
    pub type FigureTablePartialObject;

    /// A `UtiasSnapshot` returned to JS.
    #[wasm_bindgen(typescript_type = "UtiasSnapshot")]
    pub type UtiasSnapshotObject;
    /// A `UtiasSummary` returned to JS.
    #[wasm_bindgen(typescript_type = "UtiasSummary")]
    pub type UtiasSummaryObject;
}
