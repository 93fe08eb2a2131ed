//! The chapter's figures, computed from the labs (`examples/chapter_figures.rs` prints
//! them; `tests/figures_*.rs` assert them). Every number is a Monte-Carlo statistic
//! over seeds `1..=seeds` (run i of a NEES lab uses `run_seed(seed, i)`).

use crate::filter::consistency::{inside_fraction, mean_chi2_band};
use crate::filter::landmark_index;
use crate::labs::{
    pose_sigma, LoopConfig, LoopLab, NeesConfig, NeesLab, PoisonedConfig, PoisonedWeb, ScalingConfig, ScalingMeter,
    ScalingPoint,
};
use crate::sim::WorldConfig;
use crate::{Event, SlamError};

/// Beacons west of this x (m) are the west cluster, the others the east cluster.
pub const CLUSTER_SPLIT_X: f64 = 5.0;

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

// ---------------------------------------------------------------------------- F1

/// F1: claimed map σ and actual map RMSE after one lap, honest and ablated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct F1 {
    pub seeds: usize,
    pub steps: usize,
    pub honest_claim_m: f64,
    pub honest_rmse_m: f64,
    pub ablated_claim_m: f64,
    pub ablated_rmse_m: f64,
}

impl F1 {
    pub fn honest_ratio(&self) -> f64 {
        self.honest_rmse_m / self.honest_claim_m
    }
    pub fn ablated_ratio(&self) -> f64 {
        self.ablated_rmse_m / self.ablated_claim_m
    }
}

/// The means over seeds of the claim and of the RMSE after one lap.
pub fn f1(world: &WorldConfig, seeds: usize) -> Result<F1, SlamError> {
    let steps = world.steps_per_lap();
    let mut out = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
    for seed in 1..=seeds as u64 {
        for (k, diagonal_only) in [false, true].into_iter().enumerate() {
            let mut lab = LoopLab::new(LoopConfig { world: world.clone(), seed, diagonal_only })?;
            let s = lab.step(steps);
            out[2 * k].push(s.claimed_map_sigma_m);
            out[2 * k + 1].push(s.map_rmse_m);
        }
    }
    Ok(F1 {
        seeds,
        steps,
        honest_claim_m: mean(&out[0]),
        honest_rmse_m: mean(&out[1]),
        ablated_claim_m: mean(&out[2]),
        ablated_rmse_m: mean(&out[3]),
    })
}

// ---------------------------------------------------------------------------- F2

/// F2: the map's floors after two laps.
#[derive(Debug, Clone, PartialEq)]
pub struct F2 {
    pub seeds: usize,
    pub steps: usize,
    /// Mean over seeds of each west landmark's σ, per coordinate: (beacon, σx, σy).
    pub west: Vec<(usize, f64, f64)>,
    /// RMS of those σ.
    pub west_sigma_m: f64,
    pub west_sigma_min_m: f64,
    pub west_sigma_max_m: f64,
    /// Mean over seeds and east landmarks of σy (the corridor runs along x).
    pub east_cross_sigma_m: f64,
    /// Mean over seeds of each east landmark's σy: (beacon, σy).
    pub east: Vec<(usize, f64)>,
}

pub fn f2(world: &WorldConfig, seeds: usize) -> Result<F2, SlamError> {
    let steps = 2 * world.steps_per_lap();
    let nb = world.beacons.len();
    let mut sx = vec![0.0; nb];
    let mut sy = vec![0.0; nb];
    let mut seen = vec![0usize; nb];
    for seed in 1..=seeds as u64 {
        let mut lab = LoopLab::new(LoopConfig { world: world.clone(), seed, diagonal_only: false })?;
        lab.step(steps);
        let f = lab.filter();
        for (j, id) in f.landmark_ids().into_iter().enumerate() {
            let b = id as usize;
            let l = landmark_index(j);
            sx[b] += f.covariance_entry(l, l).unwrap_or(f64::NAN).sqrt();
            sy[b] += f.covariance_entry(l + 1, l + 1).unwrap_or(f64::NAN).sqrt();
            seen[b] += 1;
        }
    }
    let mut west = Vec::new();
    let mut east = Vec::new();
    for b in 0..nb {
        if seen[b] == 0 {
            continue;
        }
        let (x, y) = (sx[b] / seen[b] as f64, sy[b] / seen[b] as f64);
        if world.beacons[b][0] < CLUSTER_SPLIT_X {
            west.push((b, x, y));
        } else {
            east.push((b, y));
        }
    }
    let all: Vec<f64> = west.iter().flat_map(|w| [w.1, w.2]).collect();
    let rms = (all.iter().map(|s| s * s).sum::<f64>() / all.len().max(1) as f64).sqrt();
    Ok(F2 {
        seeds,
        steps,
        west_sigma_m: rms,
        west_sigma_min_m: all.iter().copied().fold(f64::INFINITY, f64::min),
        west_sigma_max_m: all.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        east_cross_sigma_m: mean(&east.iter().map(|e| e.1).collect::<Vec<_>>()),
        west,
        east,
    })
}

// ---------------------------------------------------------------------------- F3

/// F3: the loop closure's collapse of the pose σ.
#[derive(Debug, Clone, PartialEq)]
pub struct F3 {
    pub seeds: usize,
    /// Per seed: σ before / min σ over the next 10 frames (NaN if no closure happened).
    pub factors: Vec<f64>,
    /// Per seed: the frame of the re-sighting.
    pub closure_steps: Vec<usize>,
    pub collapse_factor: f64,
}

/// Blind frames that must precede the re-sighting.
pub const F3_BLIND_STEPS: usize = 40;
/// Frames after the re-sighting over which the minimum is taken.
pub const F3_WINDOW: usize = 10;

/// The pose σ on the last frame before the first re-sighting (a `Matched` event) of a
/// west beacon that follows at least 40 frames without any detection, over the
/// smallest pose σ of the 10 frames from the re-sighting on; the median over seeds.
pub fn f3(world: &WorldConfig, seeds: usize) -> Result<F3, SlamError> {
    let limit = 3 * world.steps_per_lap();
    let mut factors = Vec::new();
    let mut closure_steps = Vec::new();
    for seed in 1..=seeds as u64 {
        let mut lab = LoopLab::new(LoopConfig { world: world.clone(), seed, diagonal_only: false })?;
        let mut prev = lab.snapshot();
        let mut factor = f64::NAN;
        let mut at = 0;
        while prev.step < limit {
            let s = lab.step(1);
            let resighted = s.events.iter().any(|e| match e {
                Event::Matched { landmark, .. } => {
                    world.beacons.get(*landmark as usize).is_some_and(|b| b[0] < CLUSTER_SPLIT_X)
                }
                _ => false,
            });
            if resighted && prev.blind_steps >= F3_BLIND_STEPS {
                let before = prev.pose_sigma_m;
                let mut min = s.pose_sigma_m;
                for _ in 1..F3_WINDOW {
                    lab.step(1);
                    min = min.min(pose_sigma(lab.filter()));
                }
                factor = before / min;
                at = s.step;
                break;
            }
            prev = s;
        }
        factors.push(factor);
        closure_steps.push(at);
    }
    let mut sorted = factors.clone();
    Ok(F3 { seeds, collapse_factor: median(&mut sorted), factors, closure_steps })
}

// ---------------------------------------------------------------------------- F4

/// One loop length's 40-run NEES.
#[derive(Debug, Clone, PartialEq)]
pub struct NeesRun {
    pub loop_length_m: f64,
    pub runs: usize,
    pub steps: usize,
    pub inside_fraction: f64,
    pub last_third_mean: f64,
    /// The mean lies outside the band at every step of the last third.
    pub leaves_and_stays_out: bool,
    pub mean_nees: Vec<f64>,
}

pub fn nees_run(world: &WorldConfig, loop_length_m: f64, runs: usize, laps: f64) -> Result<NeesRun, SlamError> {
    let world = WorldConfig { straight_length_m: loop_length_m, ..world.clone() };
    let mut lab = NeesLab::new(NeesConfig { world, runs, laps, seed: 1, probability: 0.95 })?;
    lab.advance(usize::MAX);
    let band = lab.band();
    let m = lab.mean_nees();
    let third = &m[m.len() - m.len() / 3..];
    Ok(NeesRun {
        loop_length_m,
        runs,
        steps: m.len(),
        inside_fraction: inside_fraction(m, band),
        last_third_mean: mean(third),
        leaves_and_stays_out: third.iter().all(|&v| v > band.1 || v < band.0),
        mean_nees: m.to_vec(),
    })
}

#[derive(Debug, Clone, PartialEq)]
pub struct F4 {
    pub runs: usize,
    pub laps: f64,
    pub band: (f64, f64),
    pub single_band: (f64, f64),
    pub short: NeesRun,
    pub long: NeesRun,
    /// Every loop length tried by the sweep, in order.
    pub sweep: Vec<(f64, bool)>,
    pub shortest_leaving_loop_m: Option<f64>,
}

/// F4 at the short and long loop lengths, and the sweep `sweep_from, +2, …, sweep_to`
/// for the shortest loop that leaves the band and stays out.
pub fn f4(
    world: &WorldConfig,
    runs: usize,
    laps: f64,
    short_m: f64,
    long_m: f64,
    sweep_from: f64,
    sweep_to: f64,
) -> Result<F4, SlamError> {
    let short = nees_run(world, short_m, runs, laps)?;
    let long = nees_run(world, long_m, runs, laps)?;
    let mut sweep = Vec::new();
    let mut shortest = None;
    let mut length = sweep_from;
    while length <= sweep_to + 1e-9 {
        let out = if length == short_m {
            short.leaves_and_stays_out
        } else if length == long_m {
            long.leaves_and_stays_out
        } else {
            nees_run(world, length, runs, laps)?.leaves_and_stays_out
        };
        sweep.push((length, out));
        if out {
            shortest = Some(length);
            break;
        }
        length += 2.0;
    }
    Ok(F4 {
        runs,
        laps,
        band: mean_chi2_band(runs, 3, 0.95),
        single_band: mean_chi2_band(1, 3, 0.95),
        short,
        long,
        sweep,
        shortest_leaving_loop_m: shortest,
    })
}

// ---------------------------------------------------------------------------- F5

#[derive(Debug, Clone, PartialEq)]
pub struct F5 {
    pub seeds: usize,
    pub laps: f64,
    pub gates: Vec<f64>,
    /// Mean over seeds of the live duplicates after the laps, per gate.
    pub duplicates_by_gate: Vec<f64>,
    /// Mean over seeds of the wrong associations during the laps, per gate.
    pub wrong_associations_by_gate: Vec<f64>,
    pub clutter_rate: f64,
    pub clutter_steps: usize,
    pub false_landmarks_with_provisional: f64,
    pub false_landmarks_without_provisional: f64,
}

pub const F5_GATES: [f64; 4] = [3.0, 5.99, 9.21, 20.0];

pub fn f5(
    world: &WorldConfig,
    seeds: usize,
    gates: &[f64],
    clutter_rate: f64,
    clutter_steps: usize,
) -> Result<F5, SlamError> {
    let laps = 3.0;
    let steps = 3 * world.steps_per_lap();
    let defaults = PoisonedConfig::default();
    let mut duplicates = Vec::new();
    let mut wrong = Vec::new();
    for &gate in gates {
        let (mut d, mut w) = (0.0, 0.0);
        for seed in 1..=seeds as u64 {
            let config = PoisonedConfig {
                world: WorldConfig { clutter_rate: 0.0, ..world.clone() },
                seed,
                gate,
                ..defaults.clone()
            };
            let s = PoisonedWeb::new(config)?.step(steps);
            d += s.duplicates as f64;
            w += s.wrong_associations as f64;
        }
        duplicates.push(d / seeds as f64);
        wrong.push(w / seeds as f64);
    }
    let mut false_with = 0.0;
    let mut false_without = 0.0;
    for seed in 1..=seeds as u64 {
        for provisional in [true, false] {
            let config = PoisonedConfig {
                world: WorldConfig { clutter_rate, ..world.clone() },
                seed,
                provisional,
                ..defaults.clone()
            };
            let s = PoisonedWeb::new(config)?.step(clutter_steps);
            if provisional {
                false_with += s.false_landmarks as f64;
            } else {
                false_without += s.false_landmarks as f64;
            }
        }
    }
    Ok(F5 {
        seeds,
        laps,
        gates: gates.to_vec(),
        duplicates_by_gate: duplicates,
        wrong_associations_by_gate: wrong,
        clutter_rate,
        clutter_steps,
        false_landmarks_with_provisional: false_with / seeds as f64,
        false_landmarks_without_provisional: false_without / seeds as f64,
    })
}

// ---------------------------------------------------------------------------- F6

#[derive(Debug, Clone, PartialEq)]
pub struct F6 {
    pub points: Vec<ScalingPoint>,
}

pub const F6_COUNTS: [usize; 3] = [8, 64, 256];

pub fn f6(counts: &[usize], clock: &mut dyn FnMut() -> f64) -> Result<F6, SlamError> {
    let mut meter =
        ScalingMeter::new(ScalingConfig { landmark_counts: counts.to_vec(), updates_per_point: 5, seed: 1 })?;
    let mut points = Vec::new();
    for &n in counts {
        points.push(meter.measure(n, clock)?);
    }
    Ok(F6 { points })
}
