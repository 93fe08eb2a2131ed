//! One pure-Rust driver per widget: loop lab (w14.1), NEES (w14.2), scaling meter
//! (w14.3) and poisoned web (w14.4). Each steps a [`Simulator`]
//! and an [`EkfSlam`] and hands out plain snapshots; none of them holds estimation
//! logic of its own beyond bookkeeping against the truth.
//!
//! # Public API (stable; the wasm layer wraps exactly this)
//!
//! Every lab follows one pattern: a `XxxConfig` with `Default` (the chapter's setup),
//! `XxxLab::new(config) -> Result<Self, SlamError>` that validates before it builds,
//! `step(&mut self, k) -> XxxSnapshot` that advances k frames (k = 0 just reads), and
//! `filter(&self) -> &EkfSlam` for μ and Σ. Snapshots are plain structs of numbers,
//! `[f64; 3]`, `Vec`s and the small enums [`Event`] and [`Detection`]. A frame the
//! filter refuses (an error) leaves the filter unchanged and is counted in
//! `rejected_frames`; `step` never panics.
//!
//! ```text
//! // common
//! pub fn filter_config(world: &WorldConfig) -> Config          // the rigged filter for a world
//! pub fn state_hash(filter: &EkfSlam) -> u64                    // FNV-1a over μ and packed Σ bits
//! pub fn claimed_map_sigma(filter: &EkfSlam) -> f64            // RMS marginal σ over landmarks × coords
//! pub fn pose_sigma(filter: &EkfSlam) -> f64                   // √((Σxx[0,0] + Σxx[1,1]) / 2)
//! pub fn run_seed(seed: u64, run: usize) -> u64                // Monte-Carlo run i's seed
//! pub mod figures                                              // F1–F6, the table and its JSON
//!
//! // w14.1
//! pub struct LoopConfig { world: WorldConfig, seed: u64, diagonal_only: bool }
//! impl LoopLab {
//!     pub fn new(config: LoopConfig) -> Result<LoopLab, SlamError>;
//!     pub fn step(&mut self, k: usize) -> LoopSnapshot;
//!     pub fn snapshot(&self) -> LoopSnapshot;
//!     pub fn set_diagonal_only(&mut self, on: bool);
//!     pub fn diagonal_only(&self) -> bool;
//!     pub fn filter(&self) -> &EkfSlam;
//!     pub fn world(&self) -> &Simulator;                       // beacons, path, truth
//!     pub fn config(&self) -> &LoopConfig;
//!     pub fn map_rmse(&self) -> f64;
//! }
//! pub struct LoopSnapshot { step, laps, true_pose: [f64;3], pose: [f64;3], pose_covariance: [f64;9],
//!     pose_sigma_m, heading_sigma_rad, claimed_map_sigma_m, map_rmse_m, landmark_count, nees,
//!     entries_touched: u64, blind_steps, rejected_frames, detections: Vec<Detection>, events: Vec<Event> }
//!
//! // w14.2
//! pub struct NeesConfig { world: WorldConfig, runs: usize /*40*/, laps: f64 /*2*/, seed: u64, probability: f64 /*0.95*/ }
//! impl NeesLab {
//!     pub fn new(config: NeesConfig) -> Result<NeesLab, SlamError>;
//!     pub fn advance(&mut self, budget_steps: usize) -> f64;   // run-steps; returns progress ∈ [0, 1]
//!     pub fn step(&mut self, k: usize) -> NeesSnapshot;        // k time steps of all runs
//!     pub fn snapshot(&self) -> NeesSnapshot;
//!     pub fn mean_nees(&self) -> &[f64];                       // per completed time step
//!     pub fn single_run_nees(&self) -> &[f64];                 // run 0, per step it has done
//!     pub fn band(&self) -> (f64, f64);                        // 95% band for the M-run mean
//!     pub fn single_band(&self) -> (f64, f64);                 // 95% band for one run
//!     pub fn progress(&self) -> f64; pub fn is_done(&self) -> bool;
//!     pub fn steps_per_run(&self) -> usize;
//!     pub fn filter(&self) -> &EkfSlam;                        // run 0
//!     pub fn run_filter(&self, run: usize) -> Option<&EkfSlam>;
//!     pub fn run_world(&self, run: usize) -> Option<&Simulator>;
//! }
//! pub struct NeesSnapshot { steps_done, steps_per_run, progress, mean_nees, single_nees,
//!     band: [f64;2], single_band: [f64;2], inside_fraction }
//!
//! // w14.3
//! pub struct ScalingConfig { landmark_counts: Vec<usize>, updates_per_point: usize, seed: u64 }
//! impl ScalingMeter {
//!     pub fn new(config: ScalingConfig) -> Result<ScalingMeter, SlamError>;
//!     pub fn measure(&mut self, n: usize, clock: &mut dyn FnMut() -> f64) -> Result<ScalingPoint, SlamError>;
//!     pub fn step(&mut self, clock: &mut dyn FnMut() -> f64) -> Option<ScalingPoint>; // next N of the schedule
//!     pub fn points(&self) -> &[ScalingPoint];
//!     pub fn fit(&self) -> Option<ScalingFit>;
//!     pub fn filter(&self) -> Option<&EkfSlam>;               // the last filter measured
//! }
//! pub fn build_dense_filter(n: usize, seed: u64) -> Result<EkfSlam, SlamError>; // N ≤ MAX_SCALING_LANDMARKS
//! pub fn fit_points(points: &[ScalingPoint]) -> Option<ScalingFit>;
//! pub struct ScalingPoint { landmarks, dim, entries_per_update: u64, entries_per_prediction: u64,
//!     ms_per_update, updates, covariance_bytes }
//! pub struct ScalingFit { c0, c1, c2 /* ms = c0 + c1 N + c2 N² */, exponent /* log-log slope */ }
//!
//! // w14.4
//! pub struct PoisonedConfig { world: WorldConfig, seed: u64, gate: f64 /*χ² value, 9.21*/,
//!     new_over_gate: f64 /*1.5*/, provisional: bool, use_log_det: bool }
//! impl PoisonedWeb {
//!     pub fn new(config: PoisonedConfig) -> Result<PoisonedWeb, SlamError>;
//!     pub fn step(&mut self, k: usize) -> PoisonedSnapshot;
//!     pub fn snapshot(&self) -> PoisonedSnapshot;
//!     pub fn landmarks(&self) -> Vec<LandmarkStatus>;         // per slot: origin, nearest beacon, flags
//!     pub fn filter(&self) -> &EkfSlam;
//!     pub fn world(&self) -> &Simulator;
//! }
//! pub struct PoisonedSnapshot { step, laps, true_pose, pose, gate, new_threshold, landmark_count,
//!     candidate_count, duplicates, false_landmarks, wrong_associations, retirements, births,
//!     matches, rejections, rejected_frames, detections: Vec<Detection>, events: Vec<WebEvent> }
//! pub fn chi2_2_probability(gate: f64) -> f64                  // 1 − e^(−γ/2), how the gate reaches the filter
//! pub struct WebEvent { event: Event, beacon: Option<usize>, wrong: bool }
//! pub struct LandmarkStatus { id, origin: Option<usize>, nearest_beacon: Option<usize>,
//!     duplicate: bool, false_landmark: bool, existence }
//! ```

pub mod figures;
mod loop_lab;
mod nees;
mod poisoned;
mod scaling;

pub use loop_lab::{LoopConfig, LoopLab, LoopSnapshot};
pub use nees::{NeesConfig, NeesLab, NeesSnapshot, MAX_LAPS, MAX_RUNS};
pub use poisoned::{chi2_2_probability, LandmarkStatus, PoisonedConfig, PoisonedSnapshot, PoisonedWeb, WebEvent};
pub use scaling::{
    build_dense_filter, fit_points, ScalingConfig, ScalingFit, ScalingMeter, ScalingPoint, MAX_SCALING_LANDMARKS,
};

pub use crate::sim::{Detection, Simulator, WorldConfig};
pub use crate::{EkfSlam, Event, SlamError};

use nalgebra::{Matrix3, Vector3};

use crate::filter::Config;

/// The filter the chapter's lab runs against `world`: its noise, its sensor and its
/// prior are the world's, exactly ("rigged in the filter's favour").
pub fn filter_config(world: &WorldConfig) -> Config {
    let s = world.initial_sigma;
    Config {
        noise: world.noise,
        sensor: world.sensor,
        initial_covariance: Matrix3::from_diagonal(&Vector3::new(s[0] * s[0], s[1] * s[1], s[2] * s[2])),
        max_dt: Config::default().max_dt.max(world.dt),
        ..Config::default()
    }
}

/// FNV-1a (64-bit) over the little-endian bytes of every f64 of μ, then of Σ's packed
/// lower triangle. Two filters hash equal only if their states are bit-identical
/// (up to hash collisions); the wasm build checks the native value.
pub fn state_hash(filter: &EkfSlam) -> u64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut h = OFFSET;
    for v in filter.mean().iter().chain(filter.packed_covariance()) {
        for byte in v.to_bits().to_le_bytes() {
            h ^= byte as u64;
            h = h.wrapping_mul(PRIME);
        }
    }
    h
}

/// The claimed map σ: the RMS, over landmarks and their two coordinates, of the
/// marginal standard deviations √Σ_jj(c, c). 0 for an empty map.
pub fn claimed_map_sigma(filter: &EkfSlam) -> f64 {
    let n = filter.landmark_count();
    if n == 0 {
        return 0.0;
    }
    let mut sum = 0.0;
    for j in 0..n {
        let l = crate::filter::landmark_index(j);
        sum += filter.covariance_entry(l, l).unwrap_or(0.0) + filter.covariance_entry(l + 1, l + 1).unwrap_or(0.0);
    }
    (sum / (2 * n) as f64).sqrt()
}

/// The pose's position σ, RMS over x and y: √((Σxx(0, 0) + Σxx(1, 1)) / 2).
pub fn pose_sigma(filter: &EkfSlam) -> f64 {
    let s = filter.pose_covariance();
    (0.5 * (s[(0, 0)] + s[(1, 1)])).sqrt()
}

/// The per-coordinate RMS error of the landmarks whose id names a beacon (id = beacon
/// index), against `beacons`. 0 for an empty map.
pub(crate) fn map_rmse_by_id(filter: &EkfSlam, beacons: &[[f64; 2]]) -> f64 {
    let mu = filter.mean();
    let mut sum = 0.0;
    let mut count = 0usize;
    for (j, id) in filter.landmark_ids().into_iter().enumerate() {
        let Some(b) = beacons.get(id as usize) else { continue };
        let l = crate::filter::landmark_index(j);
        sum += (mu[l] - b[0]).powi(2) + (mu[l + 1] - b[1]).powi(2);
        count += 2;
    }
    if count == 0 {
        0.0
    } else {
        (sum / count as f64).sqrt()
    }
}

/// A per-run seed derived from a base seed (SplitMix64's finalizer), so that runs of one
/// Monte Carlo are independent streams rather than neighbouring seeds.
pub fn run_seed(seed: u64, run: usize) -> u64 {
    let mut z = seed ^ (run as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

pub(crate) fn pose_array(v: &Vector3<f64>) -> [f64; 3] {
    [v[0], v[1], v[2]]
}
