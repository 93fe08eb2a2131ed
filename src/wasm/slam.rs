//! `EkfSlam` for JavaScript: the core filter behind a class of camelCase methods.
//!
//! Every method is a conversion: JS values in, one call into [`crate::EkfSlam`], typed
//! arrays or plain objects out. Matrices leave as row-major `Float64Array`s.

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use super::config::{config_from_js, JsConfig};
use super::convert::{array_from_js_strict, error, row_major, slam_error, to_js};
use super::types::{CandidateArray, EventArray, FeatureArray, SlamConfigArg, SlamConfigObject};
use crate::filter::{Candidate, Event, Feature, FilterState, LandmarkState};
use crate::EkfSlam;

/// One feature as JS passes it: `{ r, phi, id? }`. `r` and `phi` are required; they
/// are `Option`s only so that the strict reader can pin a type error on its key.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureJs {
    pub r: Option<f64>,
    pub phi: Option<f64>,
    pub id: Option<u32>,
}

/// Reads `[{ r, phi, id? }]`; a missing, unknown or mistyped key names the feature.
pub fn features_from_js(value: &JsValue) -> Result<Vec<Feature>, JsError> {
    let fs = array_from_js_strict::<FeatureJs>(value, "features")?;
    fs.into_iter()
        .enumerate()
        .map(|(i, f)| match (f.r, f.phi) {
            (Some(range), Some(bearing)) => Ok(Feature { range, bearing, id: f.id }),
            (None, _) => Err(error(format!("features[{i}]: missing field `r`"))),
            (_, None) => Err(error(format!("features[{i}]: missing field `phi`"))),
        })
        .collect()
}

/// One event as JS sees it: `{ kind, landmark?, nis?, candidate? }`.
#[derive(Debug, Clone, Copy, Serialize)]
#[serde(tag = "kind", rename_all = "camelCase")]
pub enum EventJs {
    Matched { landmark: u32, nis: f64 },
    Born { landmark: u32 },
    Candidate { candidate: u32 },
    Rejected { nis: f64 },
    Retired { landmark: u32 },
    MapFull,
}

impl From<&Event> for EventJs {
    fn from(e: &Event) -> Self {
        match *e {
            Event::Matched { landmark, nis } => EventJs::Matched { landmark, nis },
            Event::Born { landmark } => EventJs::Born { landmark },
            Event::Candidate { candidate } => EventJs::Candidate { candidate },
            Event::Rejected { nis } => EventJs::Rejected { nis },
            Event::Retired { landmark } => EventJs::Retired { landmark },
            Event::MapFull => EventJs::MapFull,
        }
    }
}

pub fn events_to_js(events: &[Event]) -> JsValue {
    to_js(&events.iter().map(EventJs::from).collect::<Vec<_>>())
}

/// A provisional candidate: world position, its 2×2 covariance row-major, sightings and
/// the frames it was first and last seen in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct CandidateJs {
    pub id: u32,
    pub position: [f64; 2],
    pub covariance: [f64; 4],
    pub sightings: u32,
    pub first_frame: u64,
    pub last_frame: u64,
}

impl From<&Candidate> for CandidateJs {
    fn from(c: &Candidate) -> Self {
        let m = &c.covariance;
        CandidateJs {
            id: c.id,
            position: [c.position[0], c.position[1]],
            covariance: [m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]],
            sightings: c.sightings,
            first_frame: c.first_frame,
            last_frame: c.last_frame,
        }
    }
}

impl From<&CandidateJs> for Candidate {
    fn from(c: &CandidateJs) -> Self {
        Candidate {
            id: c.id,
            position: nalgebra::Vector2::from(c.position),
            covariance: nalgebra::Matrix2::from_row_slice(&c.covariance),
            sightings: c.sightings,
            first_frame: c.first_frame,
            last_frame: c.last_frame,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
struct LandmarkJson {
    id: u32,
    existence: f64,
    associated: bool,
    first_estimate: [f64; 2],
}

/// The exported state. Versioned, so a page can refuse a state from another format.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
struct StateJson {
    format: String,
    version: u32,
    config: JsConfig,
    mean: Vec<f64>,
    covariance_packed: Vec<f64>,
    landmarks: Vec<LandmarkJson>,
    candidates: Vec<CandidateJs>,
    frame: u64,
    next_auto_id: u32,
    next_candidate_id: u32,
    entries_touched: u64,
    pose_first: [f64; 3],
}

const STATE_FORMAT: &str = "ekf-slam-state";
const STATE_VERSION: u32 = 1;

/// A filter's full state as a JSON string. serde_json prints every f64 in its shortest
/// round-trip form (and keeps the sign of −0.0), so parsing it back is exact.
pub fn export_state_json(f: &EkfSlam) -> String {
    let s = f.export_state();
    let js = StateJson {
        format: STATE_FORMAT.into(),
        version: STATE_VERSION,
        config: JsConfig::from_config(&s.config),
        mean: s.mean,
        covariance_packed: s.covariance_packed,
        landmarks: s
            .landmarks
            .iter()
            .map(|l| LandmarkJson {
                id: l.id,
                existence: l.existence,
                associated: l.associated,
                first_estimate: l.first_estimate,
            })
            .collect(),
        candidates: s.candidates.iter().map(CandidateJs::from).collect(),
        frame: s.frame,
        next_auto_id: s.next_auto_id,
        next_candidate_id: s.next_candidate_id,
        entries_touched: s.entries_touched,
        pose_first: s.pose_first,
    };
    // Every number in a filter is finite and every key a plain string: cannot fail.
    serde_json::to_string(&js).unwrap_or_default()
}

/// Rebuilds a filter from [`export_state_json`]'s output; the core checks that the
/// pieces fit together.
pub fn import_state_json(json: &str) -> Result<EkfSlam, JsError> {
    let js: StateJson = serde_json::from_str(json).map_err(|e| error(format!("invalid state JSON: {e}")))?;
    if js.format != STATE_FORMAT || js.version != STATE_VERSION {
        return Err(error(format!(
            "invalid state JSON: format {:?} version {}, expected {STATE_FORMAT:?} version {STATE_VERSION}",
            js.format, js.version
        )));
    }
    let config = js.config.to_config();
    let state = FilterState {
        config,
        mean: js.mean,
        covariance_packed: js.covariance_packed,
        landmarks: js
            .landmarks
            .iter()
            .map(|l| LandmarkState {
                id: l.id,
                existence: l.existence,
                associated: l.associated,
                first_estimate: l.first_estimate,
            })
            .collect(),
        candidates: js.candidates.iter().map(Candidate::from).collect(),
        frame: js.frame,
        next_auto_id: js.next_auto_id,
        next_candidate_id: js.next_candidate_id,
        entries_touched: js.entries_touched,
        pose_first: js.pose_first,
    };
    EkfSlam::from_state(state).map_err(slam_error)
}

// ------------------------------------------------------------------ shared reads
// Used by `EkfSlam` here and by the lab classes, which expose their filter's blocks.

/// Σ in ordinary coordinates (the core converts an invariant filter's storage),
/// row-major; symmetric, so nalgebra's column-major storage is the same sequence.
pub fn covariance_dense(f: &EkfSlam) -> Vec<f64> {
    f.covariance().as_slice().to_vec()
}

pub fn pose_covariance(f: &EkfSlam) -> Vec<f64> {
    row_major(&f.pose_covariance())
}

pub fn landmark_mean(f: &EkfSlam, j: u32) -> Result<Vec<f64>, JsError> {
    let m = f.landmark_mean(j as usize).map_err(slam_error)?;
    Ok(vec![m[0], m[1]])
}

pub fn landmark_covariance(f: &EkfSlam, j: u32) -> Result<Vec<f64>, JsError> {
    Ok(row_major(&f.landmark_covariance(j as usize).map_err(slam_error)?))
}

pub fn cross_covariance(f: &EkfSlam, j: u32) -> Result<Vec<f64>, JsError> {
    Ok(row_major(&f.pose_landmark_covariance(j as usize).map_err(slam_error)?))
}

pub fn correlation(f: &EkfSlam) -> Vec<f64> {
    // Symmetric, so nalgebra's column-major storage is also row-major.
    f.correlation().as_slice().to_vec()
}

pub fn pose3(p: &[f64], what: &str) -> Result<nalgebra::Vector3<f64>, JsError> {
    if p.len() != 3 {
        return Err(error(format!("{what} must have 3 entries (x, y, θ), got {}", p.len())));
    }
    Ok(nalgebra::Vector3::new(p[0], p[1], p[2]))
}

/// The EKF-SLAM filter: μ = [x y θ | m₁ₓ m₁ᵧ | …] of dimension `dim = 3 + 2N` and its
/// covariance Σ. Matrices are returned as row-major `Float64Array` copies unless the
/// method says "view".
#[wasm_bindgen(js_name = EkfSlam)]
pub struct WasmEkfSlam {
    inner: EkfSlam,
}

impl WasmEkfSlam {
    pub fn inner(&self) -> &EkfSlam {
        &self.inner
    }
    pub fn from_filter(inner: EkfSlam) -> Self {
        WasmEkfSlam { inner }
    }
}

#[wasm_bindgen(js_class = EkfSlam)]
impl WasmEkfSlam {
    /// A filter at `config.initialPose` with Σ = `config.initialCovariance` and an empty
    /// map. Every config field is optional (see `SlamConfig` for the defaults). Throws
    /// on an unknown field, a mistyped value or a value out of its domain, naming the field.
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<SlamConfigArg>) -> Result<WasmEkfSlam, JsError> {
        let c = config_from_js(config.as_ref().map(|c| c.as_ref()), "config")?;
        Ok(WasmEkfSlam { inner: EkfSlam::new(c).map_err(slam_error)? })
    }

    /// The full config, every field present.
    pub fn config(&self) -> SlamConfigObject {
        to_js(&JsConfig::from_config(self.inner.config())).into()
    }

    /// Drives the pose along the exact arc of (v, ω) for dt (m/s, rad/s, s). Throws on a
    /// non-finite input or dt outside (0, maxDt]; the filter is then unchanged.
    pub fn predict(&mut self, v: f64, omega: f64, dt: f64) -> Result<(), JsError> {
        self.inner.predict(v, omega, dt).map_err(slam_error)
    }

    /// Folds in one sensor frame `[{ r, phi, id? }]` (range in m, bearing in rad from the
    /// heading). With `id` the correspondence is known (the first sighting of an id gives
    /// birth to it); without, the filter associates. Call it once per frame, also with
    /// `[]`, so missed landmarks lose existence evidence.
    ///
    /// Returns one event per feature, in order, then one `retired` event per landmark
    /// deleted at the end of the frame. Throws on a malformed feature, a non-finite value,
    /// r ≤ 0, or a frame naming more new landmark ids than `maxLandmarks` leaves room
    /// for; the filter is then unchanged. (A bare feature that would be born into a full
    /// map is no error: its event is `mapFull`.)
    pub fn observe(&mut self, features: FeatureArray) -> Result<EventArray, JsError> {
        let fs = features_from_js(&features)?;
        let events = self.inner.observe(&fs).map_err(slam_error)?;
        Ok(events_to_js(&events).into())
    }

    /// 3 + 2N.
    #[wasm_bindgen(getter)]
    pub fn dim(&self) -> u32 {
        self.inner.dim() as u32
    }

    /// N, the number of landmarks in the map.
    #[wasm_bindgen(getter, js_name = landmarkCount)]
    pub fn landmark_count(&self) -> u32 {
        self.inner.landmark_count() as u32
    }

    /// Logical entries of the dim×dim Σ written so far: dim² per observation update
    /// (exact as a JS number up to 2⁵³).
    #[wasm_bindgen(getter, js_name = entriesTouched)]
    pub fn entries_touched(&self) -> f64 {
        self.inner.entries_touched() as f64
    }

    /// Frames observed so far.
    #[wasm_bindgen(getter)]
    pub fn frame(&self) -> f64 {
        self.inner.frame() as f64
    }

    /// γ_gate, the χ²(2) quantile of `gateProbability`.
    #[wasm_bindgen(getter)]
    pub fn gate(&self) -> f64 {
        self.inner.gate()
    }

    /// χ²_new, the χ²(2) quantile of `newProbability`.
    #[wasm_bindgen(getter, js_name = newThreshold)]
    pub fn new_threshold(&self) -> f64 {
        self.inner.new_threshold()
    }

    /// μ = [x, y, θ, m₁ₓ, m₁ᵧ, …], length `dim` (a copy).
    pub fn mean(&self) -> Vec<f64> {
        self.inner.mean().to_vec()
    }

    /// (x, y, θ), length 3.
    pub fn pose(&self) -> Vec<f64> {
        self.inner.mean()[..3].to_vec()
    }

    /// Σ, dim × dim, row-major: entry (i, j) at `i * dim + j` (a copy, dim² numbers).
    pub fn covariance(&self) -> Vec<f64> {
        covariance_dense(&self.inner)
    }

    /// Σ's storage itself, zero-copy: the packed lower triangle, row by row, entry
    /// (i, j), i ≥ j, at `i * (i + 1) / 2 + j` (length dim(dim+1)/2). It holds Σ in the
    /// filter's own error coordinates: ordinary ones, except with linearization
    /// 'rightInvariant', where it is the invariant error's covariance (use `covariance()`).
    ///
    /// The view aliases wasm memory. It is valid only until the next call that can
    /// allocate (any `observe`, `importState`, a new filter, …): when wasm memory grows
    /// its buffer is detached and the view reads as length 0, and a birth may move Σ.
    /// Re-acquire it every frame; never keep it across calls.
    #[wasm_bindgen(js_name = covarianceView)]
    pub fn covariance_view(&self) -> js_sys::Float64Array {
        // SAFETY: the view borrows Σ's buffer; the documented contract (re-acquire after
        // every mutating call) is the lifetime JS must respect, as with any wasm view.
        unsafe { js_sys::Float64Array::view(self.inner.packed_covariance()) }
    }

    /// Σxx, 3 × 3 row-major.
    #[wasm_bindgen(js_name = poseCovariance)]
    pub fn pose_covariance(&self) -> Vec<f64> {
        pose_covariance(&self.inner)
    }

    /// m_j = (x, y) of landmark slot j (0 ≤ j < landmarkCount). Throws when out of range.
    #[wasm_bindgen(js_name = landmarkMean)]
    pub fn landmark_mean(&self, j: u32) -> Result<Vec<f64>, JsError> {
        landmark_mean(&self.inner, j)
    }

    /// Σ_jj, 2 × 2 row-major. Throws when j is out of range.
    #[wasm_bindgen(js_name = landmarkCovariance)]
    pub fn landmark_covariance(&self, j: u32) -> Result<Vec<f64>, JsError> {
        landmark_covariance(&self.inner, j)
    }

    /// Σ_xj, the pose–landmark cross block, 3 × 2 row-major: entry (r, c) at `2r + c`,
    /// r over (x, y, θ), c over (mₓ, mᵧ). Throws when j is out of range.
    #[wasm_bindgen(js_name = crossCovariance)]
    pub fn cross_covariance(&self, j: u32) -> Result<Vec<f64>, JsError> {
        cross_covariance(&self.inner, j)
    }

    /// The correlation matrix ρ_ab = Σ_ab / √(Σ_aa Σ_bb), dim × dim row-major (0 where a
    /// variance is 0).
    pub fn correlation(&self) -> Vec<f64> {
        correlation(&self.inner)
    }

    /// Landmark ids by slot, length landmarkCount.
    #[wasm_bindgen(js_name = landmarkIds)]
    pub fn landmark_ids(&self) -> Vec<u32> {
        self.inner.landmark_ids()
    }

    /// The slot of the landmark with this id, or undefined.
    #[wasm_bindgen(js_name = indexOf)]
    pub fn index_of(&self, id: u32) -> Option<u32> {
        self.inner.index_of(id).map(|j| j as u32)
    }

    /// Landmark slot j's existence log-odds. Throws when j is out of range.
    pub fn existence(&self, j: u32) -> Result<f64, JsError> {
        self.inner.existence(j as usize).map_err(slam_error)
    }

    /// The provisional list.
    pub fn candidates(&self) -> CandidateArray {
        to_js(&self.inner.candidates().iter().map(CandidateJs::from).collect::<Vec<_>>()).into()
    }

    /// Deletes the landmark with this id (its two rows and columns of Σ). Throws on an
    /// unknown id.
    #[wasm_bindgen(js_name = retireLandmark)]
    pub fn retire_landmark(&mut self, id: u32) -> Result<(), JsError> {
        self.inner.retire_landmark(id).map_err(slam_error)
    }

    /// The "diagonal only" ablation: zeroes every pose–map and map–map block of Σ.
    #[wasm_bindgen(js_name = cutCorrelations)]
    pub fn cut_correlations(&mut self) {
        self.inner.cut_correlations()
    }

    /// The pose NEES ε = eᵀ Σxx⁻¹ e against a true pose [x, y, θ] (heading error wrapped).
    pub fn nees(&self, #[wasm_bindgen(js_name = truePose)] true_pose: &[f64]) -> Result<f64, JsError> {
        let p = pose3(true_pose, "truePose")?;
        self.inner.nees(&p).map_err(slam_error)
    }

    /// Everything the filter is (μ, Σ, ids, config, candidates, existence, counters) as a
    /// JSON string; `EkfSlam.importState` rebuilds it bit for bit.
    #[wasm_bindgen(js_name = exportState)]
    pub fn export_state(&self) -> String {
        export_state_json(&self.inner)
    }

    /// A filter from `exportState()`'s JSON. Throws on malformed JSON, an unknown key or
    /// a state whose pieces do not fit together.
    #[wasm_bindgen(js_name = importState)]
    pub fn import_state(json: &str) -> Result<WasmEkfSlam, JsError> {
        Ok(WasmEkfSlam { inner: import_state_json(json)? })
    }

    /// FNV-1a over the bits of μ and packed Σ, as 16 hex digits: two filters hash equal
    /// only if their states are bit-identical, on any platform.
    #[wasm_bindgen(js_name = stateHash)]
    pub fn state_hash(&self) -> String {
        super::labs::hash_hex(&self.inner)
    }

    /// An independent copy.
    #[wasm_bindgen(js_name = clone)]
    pub fn clone_filter(&self) -> WasmEkfSlam {
        WasmEkfSlam { inner: self.inner.clone() }
    }
}
