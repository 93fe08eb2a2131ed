//! One pure-Rust driver per widget of the chapter, and the chapter's figures.
//!
//! | widget | driver | what it shows |
//! | --- | --- | --- |
//! | w14.1 | [`LoopLab`] | known correspondences lap after lap: the pose ellipse swells on the blind stretch and collapses at the loop closure; the "diagonal only" ablation |
//! | w14.2 | [`NeesLab`] | M Monte-Carlo runs: the mean pose NEES per step against its χ² band (D6) |
//! | w14.3 | [`ScalingMeter`] | the wall time of one observation update against N, and its quadratic fit |
//! | w14.4 | [`PoisonedWeb`] | unknown correspondences in clutter: duplicates, false landmarks and wrong associations against the gates (D5) |
//!
//! Each lab steps a [`Simulator`] (the truth) and an [`EkfSlam`] (the estimate) and holds
//! no estimation logic of its own beyond bookkeeping against the truth. They share one
//! pattern: a `…Config` whose `Default` is the chapter's setup; `new(config)`, which
//! validates before it builds and returns [`SlamError::InvalidConfig`] naming the field;
//! `step(k)`, which advances k frames (k = 0 just reads) and returns a plain snapshot;
//! and `filter()` for μ and Σ. A frame the filter refuses leaves the filter unchanged and
//! is counted (`rejected_frames` in the loop lab and the poisoned web, a NaN NEES in the
//! NEES lab): `step` never panics. Snapshots derive
//! `Serialize` with camelCase keys, the shapes the wasm layer hands to JavaScript.
//!
//! Beside them, the exercises' longer computations, each run in small chunks (a budget
//! of frames per call, with its progress) so a page's worker can drive it and post
//! progress: [`SeedPool`] (exercise 4 over many seeds, and [`default_loop_seed`]),
//! [`LoopLengthSweep`] (exercise 5 over loop lengths), [`GateSweep`] and [`ClutterSweep`]
//! (exercises 6 and 7 over many seeds). Each summarizes its seeds or batches by a
//! [`Spread`]. Each also splits across workers: built for a [`Share`] of its cells (its
//! `share`), its partial results merged in cell order by its `merge` into the bits of the
//! one-worker run; [`NeesMonteCarlo`] does the same for the NEES lab's runs, and the
//! figure table's [`figures::FigureTable::share`] and [`figures::FigureTableMerge`] for
//! every figure's.
//!
//! [`figures`] computes the chapter's figures F1–F7 and their table, from the same code.

mod association_sweeps;
pub mod chapter;
mod chunked;
pub mod figures;
mod loop_lab;
mod loop_sweep;
mod nees;
mod nees_runs;
mod poisoned;
mod scaling;
mod seed_pool;

pub use association_sweeps::{
    list_stops_helping_at, ClutterPoint, ClutterSweep, ClutterSweepConfig, ClutterSweepMerge, ClutterSweepPartial,
    ClutterSweepResult, ClutterSweepShare, GatePoint, GateSweep, GateSweepConfig, GateSweepMerge, GateSweepPartial,
    GateSweepResult, GateSweepShare, CLUTTER_SWEEP_RATES, GATE_SWEEP_GATES, LIST_HELPS_FACTOR, MAX_ASSOCIATION_POINTS,
    MAX_ASSOCIATION_SEEDS,
};
pub use chunked::{CellResult, LandmarkSigma, LoopMark, LoopRun, Share, ShareResult, Spread, WebRun};
pub use loop_lab::{LoopConfig, LoopLab, LoopSnapshot};
pub use loop_sweep::{
    median_shortest, nees_batch_config, LoopLengthPoint, LoopLengthSweep, LoopLengthSweepConfig, LoopLengthSweepMerge,
    LoopLengthSweepPartial, LoopLengthSweepResult, LoopLengthSweepShare, LoopSweep, NeesRun, SweepStop,
    MAX_SWEEP_BATCHES, MAX_SWEEP_LENGTHS,
};
pub use nees::{
    last_third_start, nees_band, runs_for_band_fraction, NeesConfig, NeesLab, NeesSnapshot, NeesStats, MAX_LAPS,
    MAX_RUNS, MIN_BAND_FRACTION,
};
pub use nees_runs::{
    NeesMonteCarlo, NeesMonteCarloMerge, NeesMonteCarloPartial, NeesMonteCarloResult, NeesMonteCarloShare, NeesTrace,
};
pub use poisoned::{
    chi2_2_probability, LandmarkStatus, PoisonedConfig, PoisonedSnapshot, PoisonedWeb, WebEvent, CHAPTER_GATE,
};
pub use scaling::{
    build_dense_filter, fit_points, ScalingConfig, ScalingFit, ScalingMeter, ScalingPoint, KNEE_T,
    MAX_SCALING_LANDMARKS,
};
pub use seed_pool::{
    default_loop_seed, first_seed_showing_the_chapter, lap_shows_the_chapter, pool_lap, pool_rms, ClaimAndError,
    PooledLap, SeedLap, SeedPool, SeedPoolConfig, SeedPoolMerge, SeedPoolPartial, SeedPoolResult, SeedPoolShare,
    SeedRecord, DEFAULT_SEED_SEARCH_LIMIT, MAX_POOL_LAPS, MAX_POOL_SEEDS,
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

/// (x, y, θ) of a pose vector as an array.
pub(crate) fn pose_array(v: &Vector3<f64>) -> [f64; 3] {
    [v[0], v[1], v[2]]
}
