//! The EKF-SLAM filter: one Gaussian N(μ, Σ) over the pose and every landmark.
//!
//! See the crate docs for the notation and the memory layout. Each derivation of the
//! chapter, and each other concern, has its own file; all of them add methods to the one
//! type [`EkfSlam`] defined here:
//!
//! | chapter | what | file |
//! | --- | --- | --- |
//! | D1 | prediction: the exact arc, Σxx ← Gx Σxx Gxᵀ + R_t, Σxm ← Gx Σxm, O(N) | `predict.rs` |
//! | D2 | birth by inverting the measurement; retirement (`retire_landmark`) | `birth.rs` |
//! | D3 | linearizing an observation, ΣHᵀ, the gain, the one-pass downdate, the joint stacked update | `correct.rs` |
//! | D4 | (a theorem, no code of its own: tested in `tests/core_worked_example.rs`) | — |
//! | D5 | gating and ranking, the provisional list, expected-in-view, existence log-odds and retirement | `associate.rs` |
//! | D5 | joint compatibility branch and bound, the alternative to individual ML | `jcbb.rs` |
//! | D6 | NEES, NIS and χ² bands | `consistency.rs` (the filter's read: `EkfSlam::nees` in `access.rs`) |
//! | — | one frame: its validation, the sequential and joint folds | `observe.rs` |
//! | — | a frame's vocabulary: the [`Feature`]s `observe` takes, the [`Event`]s it returns | `frame.rs` |
//! | — | the reads: μ, Σ and its blocks, correlation, ids, existence, NEES | `access.rs` |
//! | — | the "diagonal only" ablation of w14.1 (`cut_correlations`) | `ablation.rs` |
//! | — | the models and their Jacobians (motion, measurement, inverse measurement) | `models.rs` |
//! | — | the chapter's first exit: first-estimates and right-invariant linearization | `linearization.rs` |
//! | — | Σ's packed storage and its kernels | `covariance.rs` |
//! | — | the covariance invariant: Σ positive semi-definite within τ, checked scale-free | `psd.rs` |
//! | — | configuration and the chapter's defaults; errors; export/import | `config.rs`, `error.rs`, `state.rs` |

mod ablation;
mod access;
mod associate;
mod birth;
mod config;
pub mod consistency;
mod correct;
mod covariance;
mod error;
mod frame;
mod jcbb;
pub mod linearization;
pub mod models;
mod observe;
mod predict;
pub mod psd;
pub(crate) mod serde_form;
mod state;

use nalgebra::{Matrix2, Vector2, Vector3};
use serde::{Deserialize, Serialize};

pub use access::Innovation;
pub use config::{
    chi2_quantile, Association, AssociationConfig, Config, Linearization, NoiseConfig, SensorConfig, UpdateMode,
    MIN_SENSOR_SIGMA,
};
pub use correct::{CorrectionPolicy, COMFORT, JOSEPH_BUDGET, SHORT_FORM_BUDGET, VERIFY_MAX_DIM};
pub use covariance::{packed_len, row_offset, PackedSymmetric};
pub use error::{Result, SlamError};
pub use frame::{Event, Feature};
pub use jcbb::{FramePairing, JcbbStats, JointInnovation};
pub use serde_form::Metric;
pub use state::{FilterState, LandmarkState};

use crate::math::wrap_angle;

/// Index of landmark j's x coordinate in μ and Σ: `3 + 2j`.
#[inline(always)]
pub const fn landmark_index(j: usize) -> usize {
    3 + 2 * j
}

/// A provisional landmark: a point on the shadow map that no filter update touches.
/// Serde form: camelCase keys, `position` as [x, y], `covariance` as 4 numbers row-major.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "CandidateInfo"))]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct Candidate {
    /// Its id, counted separately from landmark ids.
    pub id: u32,
    /// World position, fused from its sightings by their information.
    #[serde(with = "serde_form::row_major")]
    #[cfg_attr(feature = "typescript", ts(type = "[number, number]"))]
    pub position: Vector2<f64>,
    /// The 2×2 covariance of `position` (world frame).
    #[serde(with = "serde_form::row_major")]
    #[cfg_attr(feature = "typescript", ts(type = "[number, number, number, number]"))]
    pub covariance: Matrix2<f64>,
    /// Consistent sightings so far; at `promote_after` it becomes a landmark.
    pub sightings: u32,
    /// The frame ([`EkfSlam::frame`]) of its first sighting; it expires
    /// `candidate_window` frames later.
    pub first_frame: u64,
    /// The frame of its latest sighting (one sighting per frame at most).
    pub last_frame: u64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Landmark {
    id: u32,
    existence: f64,
    /// Born by association (its id was assigned by the filter). Only these are subject
    /// to existence bookkeeping: a caller that names a landmark asserts it exists.
    associated: bool,
    /// The estimate at birth, kept for first-estimate linearization.
    first_estimate: Vector2<f64>,
}

/// Reused buffers, so that an update allocates nothing once the map stops growing.
#[derive(Debug, Clone, Default)]
struct Scratch {
    p: Vec<f64>,
    k: Vec<f64>,
    /// The correction Kν, for the invariant filter's retraction.
    delta: Vec<f64>,
    /// μ ⊕ Kν, computed here and checked before it replaces μ.
    mean: Vec<f64>,
    /// Q' = ΣHᵀ − ½ K S, the Joseph form's second factor.
    q: Vec<f64>,
    /// An extreme correction's posterior, computed here and checked before it is kept.
    posterior: PackedSymmetric,
    /// b_r = Σ_c |H_rc| √Σ_cc per measurement row, for the correction's rounding bounds.
    b: Vec<f64>,
}

/// The EKF-SLAM filter: μ = [x y θ | m1x m1y | …] and Σ (dimension 3 + 2N), with
/// landmark ids, a provisional list and existence log-odds.
#[derive(Debug, Clone)]
pub struct EkfSlam {
    config: Config,
    gate: f64,
    new_threshold: f64,
    mu: Vec<f64>,
    sigma: PackedSymmetric,
    landmarks: Vec<Landmark>,
    candidates: Vec<Candidate>,
    frame: u64,
    next_auto_id: u32,
    next_candidate_id: u32,
    entries_touched: u64,
    /// x̂ₖ|ₖ₋₁, the pose's first estimate at the current time (its last prediction).
    pose_first: Vector3<f64>,
    scratch: Scratch,
    /// Work counters of joint association (not state: not exported, not compared).
    jcbb_stats: JcbbStats,
    /// Which forms corrections may use (a test and benchmark hook; not state).
    correction_policy: correct::CorrectionPolicy,
    /// During `observe`, the frame's new ids not yet born: the map room they were
    /// validated against, which a bare feature's birth may not take. Zero between calls.
    reserved_births: usize,
}

impl PartialEq for EkfSlam {
    /// Two filters are equal when their states are bit-identical (scratch, the JCBB
    /// work counters and the correction policy excluded).
    fn eq(&self, other: &Self) -> bool {
        self.config == other.config
            && self.mu.iter().map(|v| v.to_bits()).eq(other.mu.iter().map(|v| v.to_bits()))
            && self.sigma.as_packed().iter().map(|v| v.to_bits()).eq(other
                .sigma
                .as_packed()
                .iter()
                .map(|v| v.to_bits()))
            && self.landmarks == other.landmarks
            && self.candidates == other.candidates
            && self.frame == other.frame
            && self.next_auto_id == other.next_auto_id
            && self.next_candidate_id == other.next_candidate_id
            && self.entries_touched == other.entries_touched
            && self.pose_first.map(f64::to_bits) == other.pose_first.map(f64::to_bits)
    }
}

impl EkfSlam {
    /// A filter at `config.initial_pose` (heading wrapped) with Σ = Σxx,0 and an empty map.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] naming the first field out of its domain
    /// (see [`Config::validate`]).
    pub fn new(config: Config) -> Result<Self> {
        config.validate()?;
        let mut sigma = PackedSymmetric::zeros(3);
        for i in 0..3 {
            for j in 0..=i {
                sigma.set(i, j, config.initial_covariance[(i, j)]);
            }
        }
        let mut mu = config.initial_pose.as_slice().to_vec();
        mu[2] = wrap_angle(mu[2]);
        let pose_first = Vector3::new(mu[0], mu[1], mu[2]);
        Ok(EkfSlam {
            gate: config.gate(),
            new_threshold: config.new_threshold(),
            config,
            mu,
            sigma,
            landmarks: Vec::new(),
            candidates: Vec::new(),
            frame: 0,
            next_auto_id: 0,
            next_candidate_id: 0,
            entries_touched: 0,
            pose_first,
            scratch: Scratch::default(),
            jcbb_stats: JcbbStats::default(),
            correction_policy: correct::CorrectionPolicy::Guarded,
            reserved_births: 0,
        })
    }
}
