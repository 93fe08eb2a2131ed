//! F1, the ablation: the honest filter against the diagonal-only one that cuts the
//! cross-covariance threads. The honest claim matches its error; the ablated filter
//! claims millimetres and misses by decimetres.

use serde::Serialize;

use super::table::{fixed, num, Measured, Row, Target};
use crate::labs::{pool_lap, SeedPool, SeedPoolConfig, SeedPoolResult};
use crate::sim::WorldConfig;
use crate::SlamError;

/// F1: claimed map σ and actual map RMSE after one lap, honest and ablated, each pooled
/// (RMS) over seeds `1..=seeds` — exercise 4's [`SeedPool`] over one lap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct F1 {
    /// Seeds pooled.
    pub seeds: usize,
    /// Frames driven: one lap.
    pub steps: usize,
    /// The honest filter's claimed map σ (m): RMS marginal σ over landmarks and coordinates.
    pub honest_claim_m: f64,
    /// The honest filter's map RMSE against the true beacons (m).
    pub honest_rmse_m: f64,
    /// The diagonal-only filter's claimed map σ (m).
    pub ablated_claim_m: f64,
    /// The diagonal-only filter's map RMSE (m).
    pub ablated_rmse_m: f64,
}

impl F1 {
    /// Honest RMSE over honest claim: about 1 for a consistent filter.
    pub fn honest_ratio(&self) -> f64 {
        self.honest_rmse_m / self.honest_claim_m
    }
    /// Ablated RMSE over ablated claim: how far the ablated filter overstates its certainty.
    pub fn ablated_ratio(&self) -> f64 {
        self.ablated_rmse_m / self.ablated_claim_m
    }

    /// F1's rows of the figure table.
    pub fn rows(&self) -> Vec<Row> {
        vec![
            Row::new(
                "F1",
                "honest claimed map σ after one lap (m)",
                "0.15",
                format!("{:.3}", self.honest_claim_m),
                Measured::Value(self.honest_claim_m),
                Target::Range(fixed(0.10, 2), fixed(0.22, 2)),
            ),
            Row::new(
                "F1",
                "honest map RMSE / claimed σ",
                "0.36 / 0.15 = 2.4",
                format!("{:.3} / {:.3} = {:.2}", self.honest_rmse_m, self.honest_claim_m, self.honest_ratio()),
                Measured::Value(self.honest_ratio()),
                Target::Range(fixed(0.8, 1), fixed(3.0, 1)),
            ),
            Row::new(
                "F1",
                "diagonal-only claimed map σ (m)",
                "0.006",
                format!("{:.4}", self.ablated_claim_m),
                Measured::Value(self.ablated_claim_m),
                Target::Below(num(0.02)),
            ),
            Row::new(
                "F1",
                "diagonal-only map RMSE / claimed σ",
                "0.6 / 0.006 ≈ 100",
                format!("{:.3} / {:.4} = {:.1}", self.ablated_rmse_m, self.ablated_claim_m, self.ablated_ratio()),
                Measured::Value(self.ablated_ratio()),
                Target::Above(num(15.0)),
            ),
        ]
    }
}

impl F1 {
    /// F1 from a seed pool's first lap ([`SeedPool`]: the same runs, pooled by
    /// [`pool_rms`](crate::labs::pool_rms)). `None` if the pool has no finished seed.
    pub fn from_pool(pool: &SeedPoolResult) -> Option<F1> {
        let lap = pool_lap(&pool.per_seed, 1)?;
        Some(F1 {
            seeds: lap.seeds,
            steps: pool.steps_per_lap,
            honest_claim_m: lap.honest.claimed_sigma_m,
            honest_rmse_m: lap.honest.map_rmse_m,
            ablated_claim_m: lap.ablated.claimed_sigma_m,
            ablated_rmse_m: lap.ablated.map_rmse_m,
        })
    }
}

/// The seed pool F1 is: seeds `1..=seeds`, one lap.
pub fn f1_pool(world: &WorldConfig, seeds: usize) -> SeedPoolConfig {
    SeedPoolConfig { world: world.clone(), first_seed: 1, seeds, laps: 1 }
}

/// F1 on `world` over seeds `1..=seeds`.
///
/// # Errors
/// Returns the pool's [`SlamError`] if `world` is not a valid world or `seeds` is outside
/// 1..=[`MAX_POOL_SEEDS`](crate::labs::MAX_POOL_SEEDS).
pub fn f1(world: &WorldConfig, seeds: usize) -> Result<F1, SlamError> {
    let pool = SeedPool::run(f1_pool(world, seeds))?;
    F1::from_pool(&pool).ok_or(SlamError::InvalidConfig { field: "seeds", reason: "no seed was run".into() })
}
