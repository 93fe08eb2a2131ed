//! F2, the map's floors: after two laps the west landmarks, seen from the start, sit
//! at the prior's σ₀; the east landmarks, mapped once per lap across a blind corridor,
//! keep the pose uncertainty they were mapped with across the corridor.

use serde::Serialize;

use super::f1_ablation::{missed, target};
use super::table::{Measured, Row};
use crate::labs::chapter;
use crate::labs::chunked::{slowest_first, LoopCell, LoopRun, Plan, Stepper};
use crate::labs::{LoopConfig, LoopLab};
use crate::sim::WorldConfig;
use crate::stats::mean;
use crate::SlamError;

/// Beacons west of this x (m) are the west cluster, the others the east cluster.
pub const CLUSTER_SPLIT_X: f64 = 5.0;

/// One west landmark's marginal σ per coordinate, averaged over seeds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WestLandmark {
    /// The beacon's index in `WorldConfig::beacons`.
    pub beacon: usize,
    /// Mean over seeds of √Σ(mₓ, mₓ) (m).
    pub sigma_x_m: f64,
    /// Mean over seeds of √Σ(mᵧ, mᵧ) (m).
    pub sigma_y_m: f64,
}

/// One east landmark's cross-corridor σ, averaged over seeds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EastLandmark {
    /// The beacon's index in `WorldConfig::beacons`.
    pub beacon: usize,
    /// Mean over seeds of √Σ(mᵧ, mᵧ) (m): across the corridor, which runs along x.
    pub sigma_y_m: f64,
}

/// F2: the map's floors after two laps.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct F2 {
    /// Seeds averaged.
    pub seeds: usize,
    /// Frames driven: two laps.
    pub steps: usize,
    /// Every west landmark mapped, in beacon order.
    pub west: Vec<WestLandmark>,
    /// Mean of the west landmarks' σ over landmarks and coordinates (m): what the
    /// chapter's "about σ = 0.053 m in each coordinate" is compared with.
    pub west_sigma_mean_m: f64,
    /// RMS of the west landmarks' σ over landmarks and coordinates (m).
    pub west_sigma_m: f64,
    /// The smallest of those σ (m).
    pub west_sigma_min_m: f64,
    /// The largest of those σ (m).
    pub west_sigma_max_m: f64,
    /// Mean over east landmarks of their cross-corridor σ (m).
    pub east_cross_sigma_m: f64,
    /// Every east landmark mapped, in beacon order.
    pub east: Vec<EastLandmark>,
    /// Per seed (seed i at index i − 1): the mean σ of its west landmarks over landmarks
    /// and coordinates (m).
    pub west_sigma_mean_by_seed: Vec<f64>,
    /// Per seed: the mean cross-corridor σ of its east landmarks (m).
    pub east_cross_sigma_by_seed: Vec<f64>,
}

impl F2 {
    /// The west landmarks' σ, x then y per landmark.
    pub fn west_sigmas(&self) -> Vec<f64> {
        self.west.iter().flat_map(|w| [w.sigma_x_m, w.sigma_y_m]).collect()
    }

    /// F2's rows of the figure table, with the values of `seed` (the loop lab's default
    /// seed, when it is one of F2's) beside the means.
    pub fn rows(&self, seed: Option<u64>) -> Vec<Row> {
        // "seed s: x" for the default seed's value, when it is one of F2's seeds.
        let at = |v: &[f64]| {
            seed.and_then(|s| v.get(usize::try_from(s).ok()?.checked_sub(1)?).map(|x| format!("seed {s}: {x:.3}")))
        };
        let (west, east) = (chapter::WEST_SIGMA_M, chapter::EAST_CROSS_SIGMA_M);
        vec![
            Row::new(
                "F2",
                "west landmarks' σ per coordinate after two laps, mean over them (m)",
                &format!("{}", west.chapter),
                format!(
                    "{:.3} (each {:.3}–{:.3}{}{})",
                    self.west_sigma_mean_m,
                    self.west_sigma_min_m,
                    self.west_sigma_max_m,
                    at(&self.west_sigma_mean_by_seed).map(|n| format!("; {n}")).unwrap_or_default(),
                    missed(&west, self.west_sigma_mean_m)
                ),
                Measured::Value(self.west_sigma_mean_m),
                target(&west),
            ),
            Row::new(
                "F2",
                "east landmarks' cross-corridor σ after two laps (m)",
                &format!("{}–{}", east.lo, east.hi),
                match (at(&self.east_cross_sigma_by_seed), missed(&east, self.east_cross_sigma_m)) {
                    (Some(n), m) => format!("{:.3} ({n}{m})", self.east_cross_sigma_m),
                    (None, m) if m.is_empty() => format!("{:.3}", self.east_cross_sigma_m),
                    (None, m) => format!("{:.3} ({})", self.east_cross_sigma_m, m.trim_start_matches("; ")),
                },
                Measured::Value(self.east_cross_sigma_m),
                target(&east),
            ),
        ]
    }
}

/// F2's cells: one loop lab per seed, two laps each; the per-beacon sums of σ.
#[derive(Debug, Clone)]
pub(crate) struct F2Plan {
    world: WorldConfig,
    seeds: usize,
    steps: usize,
    next: u64,
    sx: Vec<f64>,
    sy: Vec<f64>,
    seen: Vec<usize>,
    west_by_seed: Vec<f64>,
    east_by_seed: Vec<f64>,
}

/// F2's plan on `world` over seeds `1..=seeds`.
///
/// # Errors
/// Returns the loop lab's [`SlamError`] if `world` is not a valid world.
pub(crate) fn f2_plan(world: &WorldConfig, seeds: usize) -> Result<F2Plan, SlamError> {
    world.validate()?;
    let nb = world.beacons.len();
    Ok(F2Plan {
        world: world.clone(),
        seeds,
        steps: 2 * world.steps_per_lap(),
        next: 1,
        sx: vec![0.0; nb],
        sy: vec![0.0; nb],
        seen: vec![0; nb],
        west_by_seed: Vec::new(),
        east_by_seed: Vec::new(),
    })
}

impl Plan for F2Plan {
    type Cell = LoopCell;
    fn cells(&self) -> usize {
        self.seeds
    }
    fn cell(&self, index: usize) -> Result<LoopCell, SlamError> {
        let lab = LoopLab::new(LoopConfig { world: self.world.clone(), seed: index as u64 + 1, diagonal_only: false })?;
        Ok(LoopCell::new(lab, self.steps, Vec::new(), true))
    }
    fn cell_units(&self, _: usize) -> u64 {
        self.steps as u64
    }
    fn next_index(&self) -> Option<usize> {
        (self.next <= self.seeds as u64).then(|| self.next as usize - 1)
    }
    fn take(&mut self, index: usize, run: LoopRun) {
        let (mut west, mut east) = (Vec::new(), Vec::new());
        for l in &run.landmarks {
            let b = l.id as usize;
            let (sx, sy) = (l.sigma_x_m, l.sigma_y_m);
            self.sx[b] += sx;
            self.sy[b] += sy;
            self.seen[b] += 1;
            if self.world.beacons[b][0] < CLUSTER_SPLIT_X {
                west.extend([sx, sy]);
            } else {
                east.push(sy);
            }
        }
        self.west_by_seed.push(mean(&west));
        self.east_by_seed.push(mean(&east));
        self.next = index as u64 + 2;
    }
    fn remaining_units(&self) -> u64 {
        ((self.seeds as u64 + 1).saturating_sub(self.next)) * self.steps as u64
    }
    fn wanted(&self) -> Vec<usize> {
        slowest_first(self, self.next as usize - 1..self.seeds)
    }
    fn fits(&self, _: usize, run: &LoopRun) -> bool {
        run.landmarks.iter().all(|l| (l.id as usize) < self.sx.len())
    }
}

impl F2 {
    /// F2 from its finished plan.
    pub(crate) fn from_plan(plan: &F2Plan) -> F2 {
        let world = &plan.world;
        let mut west = Vec::new();
        let mut east = Vec::new();
        for b in 0..world.beacons.len() {
            if plan.seen[b] == 0 {
                continue;
            }
            let (x, y) = (plan.sx[b] / plan.seen[b] as f64, plan.sy[b] / plan.seen[b] as f64);
            if world.beacons[b][0] < CLUSTER_SPLIT_X {
                west.push(WestLandmark { beacon: b, sigma_x_m: x, sigma_y_m: y });
            } else {
                east.push(EastLandmark { beacon: b, sigma_y_m: y });
            }
        }
        let all: Vec<f64> = west.iter().flat_map(|w| [w.sigma_x_m, w.sigma_y_m]).collect();
        let rms = (all.iter().map(|s| s * s).sum::<f64>() / all.len().max(1) as f64).sqrt();
        F2 {
            seeds: plan.seeds,
            steps: plan.steps,
            west_sigma_mean_m: mean(&all),
            west_sigma_m: rms,
            west_sigma_min_m: all.iter().copied().fold(f64::INFINITY, f64::min),
            west_sigma_max_m: all.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            east_cross_sigma_m: mean(&east.iter().map(|e| e.sigma_y_m).collect::<Vec<_>>()),
            west,
            east,
            west_sigma_mean_by_seed: plan.west_by_seed.clone(),
            east_cross_sigma_by_seed: plan.east_by_seed.clone(),
        }
    }
}

/// F2 on `world` over seeds `1..=seeds`.
///
/// # Errors
/// Returns the labs' [`SlamError`] if `world` is not a valid world.
pub fn f2(world: &WorldConfig, seeds: usize) -> Result<F2, SlamError> {
    Ok(F2::from_plan(&Stepper::new(f2_plan(world, seeds)?).run_to_end()?))
}
