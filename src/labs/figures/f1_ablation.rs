//! F1, the ablation: the honest filter against the diagonal-only one that cuts the
//! cross-covariance threads, after one lap ("after 400 steps"). The ablated filter claims
//! millimetres and misses by decimetres; the honest one claims decimetres and misses by
//! more, "the wrong side of honest but the right order of magnitude". The targets are the
//! chapter's printed numbers with their ranges ([`chapter`](crate::labs::chapter)); beside
//! the pooled numbers, the loop lab's default seed's own.

use serde::Serialize;

use super::table::{fixed, Measured, Row, Target};
use crate::labs::chapter::{self, Printed};
use crate::labs::{lap_shows_the_chapter, pool_lap, SeedLap, SeedPool, SeedPoolConfig, SeedPoolResult};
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
    /// The loop lab's default seed on this world: the first seed of the pool whose lap
    /// shows the chapter's numbers ([`lap_shows_the_chapter`]); `None` if none does.
    pub default_seed: Option<u64>,
    /// That seed's lap.
    pub default_seed_lap: Option<SeedLap>,
}

/// A bound of a printed number, as the table prints it.
fn bound(v: f64, p: &Printed) -> super::table::Num {
    fixed(v, p.digits)
}

/// `[lo, hi]`, or "at least `lo`" without an upper bound.
fn range_target(lo: f64, hi: f64, p: &Printed) -> Target {
    if hi.is_finite() {
        Target::Range(bound(lo, p), bound(hi, p))
    } else {
        Target::AtLeast(bound(lo, p))
    }
}

/// The figure table's target for a printed number: its range, or failing that its
/// lesson's floor when it has one weaker than the range.
pub fn target(p: &Printed) -> Target {
    let range = range_target(p.lo, p.hi, p);
    if p.has_floor() {
        let floor = range_target(p.floor_lo, p.floor_hi, p);
        Target::OrFloor { range: Box::new(range), floor: Box::new(floor), lesson: p.lesson }
    } else {
        range
    }
}

/// What a row adds after our value when it misses the chapter's range: by how much, and
/// that it stands on the floor (empty inside the range).
pub(crate) fn missed(p: &Printed, x: f64) -> String {
    if p.contains(x) || !p.has_floor() {
        String::new()
    } else {
        format!(
            "; {:.0} % outside the chapter's {}{}",
            100.0 * p.miss(x),
            range_target(p.lo, p.hi, p),
            if p.meets_floor(x) { ", on the lesson's floor" } else { "" }
        )
    }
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

    /// `ours`, then the default seed's value beside it when there is one, then by how
    /// much `x` misses the chapter's range of `p` ([`missed`]).
    fn beside(&self, ours: String, p: &Printed, x: f64, seed_value: impl Fn(&SeedLap) -> String) -> String {
        let seed = match (self.default_seed, &self.default_seed_lap) {
            (Some(s), Some(lap)) => format!("seed {s}: {}", seed_value(lap)),
            _ => "no seed of the pool shows the chapter's lap".to_string(),
        };
        format!("{ours} ({seed}{})", missed(p, x))
    }

    /// F1's rows of the figure table.
    pub fn rows(&self) -> Vec<Row> {
        let (h, a) = (chapter::HONEST, chapter::ABLATED);
        let lap = chapter::LAP_STEPS;
        vec![
            Row::new(
                "F1",
                "one lap (frames)",
                &format!("{} (\"after {} steps\", \"a full lap\")", lap.chapter, lap.chapter),
                format!("{}", self.steps),
                Measured::Value(self.steps as f64),
                target(&lap),
            ),
            Row::new(
                "F1",
                "honest claimed map σ after one lap (m)",
                &format!("{}", h.claimed_sigma_m.chapter),
                self.beside(format!("{:.3}", self.honest_claim_m), &h.claimed_sigma_m, self.honest_claim_m, |l| {
                    format!("{:.3}", l.honest.claimed_sigma_m)
                }),
                Measured::Value(self.honest_claim_m),
                target(&h.claimed_sigma_m),
            ),
            Row::new(
                "F1",
                "honest map RMSE after one lap (m)",
                &format!("{}", h.map_rmse_m.chapter),
                self.beside(format!("{:.3}", self.honest_rmse_m), &h.map_rmse_m, self.honest_rmse_m, |l| {
                    format!("{:.3}", l.honest.map_rmse_m)
                }),
                Measured::Value(self.honest_rmse_m),
                target(&h.map_rmse_m),
            ),
            Row::new(
                "F1",
                "honest map RMSE / claimed σ",
                &format!("{} / {} = {:.1}", h.map_rmse_m.chapter, h.claimed_sigma_m.chapter, h.ratio.chapter),
                self.beside(format!("{:.2}", self.honest_ratio()), &h.ratio, self.honest_ratio(), |l| {
                    format!("{:.2}", l.honest.ratio)
                }),
                Measured::Value(self.honest_ratio()),
                target(&h.ratio),
            ),
            Row::new(
                "F1",
                "diagonal-only claimed map σ after one lap (m)",
                &format!("{}", a.claimed_sigma_m.chapter),
                self.beside(format!("{:.4}", self.ablated_claim_m), &a.claimed_sigma_m, self.ablated_claim_m, |l| {
                    format!("{:.4}", l.ablated.claimed_sigma_m)
                }),
                Measured::Value(self.ablated_claim_m),
                target(&a.claimed_sigma_m),
            ),
            Row::new(
                "F1",
                "diagonal-only map RMSE after one lap (m)",
                &format!("{}", a.map_rmse_m.chapter),
                self.beside(format!("{:.3}", self.ablated_rmse_m), &a.map_rmse_m, self.ablated_rmse_m, |l| {
                    format!("{:.3}", l.ablated.map_rmse_m)
                }),
                Measured::Value(self.ablated_rmse_m),
                target(&a.map_rmse_m),
            ),
            Row::new(
                "F1",
                "diagonal-only map RMSE / claimed σ",
                &format!("{} / {} ≈ {:.0}", a.map_rmse_m.chapter, a.claimed_sigma_m.chapter, a.ratio.chapter),
                self.beside(format!("{:.1}", self.ablated_ratio()), &a.ratio, self.ablated_ratio(), |l| {
                    format!("{:.1}", l.ablated.ratio)
                }),
                Measured::Value(self.ablated_ratio()),
                target(&a.ratio),
            ),
        ]
    }
}

impl F1 {
    /// F1 from a seed pool's first lap ([`SeedPool`]: the same runs, pooled by
    /// [`pool_rms`](crate::labs::pool_rms)). `None` if the pool has no finished seed.
    pub fn from_pool(pool: &SeedPoolResult) -> Option<F1> {
        let lap = pool_lap(&pool.per_seed, 1)?;
        let default = pool.per_seed.iter().find(|s| s.laps.first().is_some_and(lap_shows_the_chapter));
        Some(F1 {
            seeds: lap.seeds,
            steps: pool.steps_per_lap,
            honest_claim_m: lap.honest.claimed_sigma_m,
            honest_rmse_m: lap.honest.map_rmse_m,
            ablated_claim_m: lap.ablated.claimed_sigma_m,
            ablated_rmse_m: lap.ablated.map_rmse_m,
            default_seed: default.map(|s| s.seed),
            default_seed_lap: default.and_then(|s| s.laps.first().copied()),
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
