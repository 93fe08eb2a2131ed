//! The chapter's figures, computed from the labs (`examples/chapter_figures.rs` prints
//! them; `tests/figures_*.rs` assert them). Every number is a Monte-Carlo statistic
//! over seeds `1..=seeds` (run i of a NEES lab uses `run_seed(seed, i)`).

use crate::filter::consistency::{inside_fraction, mean_chi2_band};
use crate::filter::{landmark_index, Linearization};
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

/// The claimed σ and the RMSE after one lap, each pooled (RMS) over seeds.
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
    // Pooled over seeds: the RMS of the per-seed RMS values is the RMS over seeds,
    // landmarks and coordinates together (every seed maps the same landmarks).
    let rms = |v: &[f64]| mean(&v.iter().map(|x| x * x).collect::<Vec<_>>()).sqrt();
    Ok(F1 {
        seeds,
        steps,
        honest_claim_m: rms(&out[0]),
        honest_rmse_m: rms(&out[1]),
        ablated_claim_m: rms(&out[2]),
        ablated_rmse_m: rms(&out[3]),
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

/// One loop length's M-run NEES (one batch: run i uses `run_seed(seed, i)`).
#[derive(Debug, Clone, PartialEq)]
pub struct NeesRun {
    pub loop_length_m: f64,
    pub runs: usize,
    pub seed: u64,
    pub steps: usize,
    /// Fraction of steps whose M-run mean lies inside the band.
    pub inside_fraction: f64,
    /// Mean of the M-run mean over the last third of the steps.
    pub last_third_mean: f64,
    /// The M-run mean lies outside the band at every step of the last third.
    pub leaves_and_stays_out: bool,
    pub mean_nees: Vec<f64>,
}

pub fn nees_run(
    world: &WorldConfig,
    loop_length_m: f64,
    runs: usize,
    laps: f64,
    seed: u64,
) -> Result<NeesRun, SlamError> {
    nees_run_with(world, loop_length_m, runs, laps, seed, Linearization::Standard)
}

/// [`nees_run`] with every run's filter linearized as `linearization`.
pub fn nees_run_with(
    world: &WorldConfig,
    loop_length_m: f64,
    runs: usize,
    laps: f64,
    seed: u64,
    linearization: Linearization,
) -> Result<NeesRun, SlamError> {
    let world = WorldConfig { straight_length_m: loop_length_m, ..world.clone() };
    let mut lab = NeesLab::new(NeesConfig { world, runs, laps, seed, probability: 0.95, linearization })?;
    lab.advance(usize::MAX);
    let band = lab.band();
    let m = lab.mean_nees();
    let third = &m[m.len() - m.len() / 3..];
    Ok(NeesRun {
        loop_length_m,
        runs,
        seed,
        steps: m.len(),
        inside_fraction: inside_fraction(m, band),
        last_third_mean: mean(third),
        leaves_and_stays_out: third.iter().all(|&v| v > band.1 || v < band.0),
        mean_nees: m.to_vec(),
    })
}

/// The shortest loop length of `from, from + step, …, to` whose M-run mean NEES leaves
/// the band and stays out (exercise 5), for one batch.
pub fn shortest_leaving_loop(
    world: &WorldConfig,
    runs: usize,
    laps: f64,
    seed: u64,
    sweep: (f64, f64, f64),
) -> Result<Option<f64>, SlamError> {
    shortest_leaving_loop_with(world, runs, laps, seed, sweep, Linearization::Standard)
}

/// [`shortest_leaving_loop`] for filters linearized as `linearization` (exercise 8).
pub fn shortest_leaving_loop_with(
    world: &WorldConfig,
    runs: usize,
    laps: f64,
    seed: u64,
    sweep: (f64, f64, f64),
    linearization: Linearization,
) -> Result<Option<f64>, SlamError> {
    let (from, to, step) = sweep;
    let mut k = 0;
    loop {
        let length = from + step * k as f64;
        if length > to + 1e-9 {
            return Ok(None);
        }
        if nees_run_with(world, length, runs, laps, seed, linearization)?.leaves_and_stays_out {
            return Ok(Some(length));
        }
        k += 1;
    }
}

/// What F4 needs to know.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct F4Setup {
    /// M, runs per batch (the chapter's 40).
    pub runs: usize,
    pub laps: f64,
    /// Independent batches of M runs; batch b uses base seed b. One batch's curve is
    /// one draw of the widget's chart: its level is set by M persistent errors, so the
    /// figures report the median over batches, and every batch's value alongside.
    pub batches: usize,
    pub short_loop_m: f64,
    pub long_loop_m: f64,
    /// (from, to, step) of exercise 5's sweep.
    pub sweep: (f64, f64, f64),
    /// Batches the (costlier) sweep runs over.
    pub sweep_batches: usize,
}

impl Default for F4Setup {
    fn default() -> Self {
        F4Setup {
            runs: 40,
            laps: 2.0,
            batches: 20,
            short_loop_m: 4.0,
            long_loop_m: 30.0,
            sweep: (2.0, 30.0, 2.0),
            sweep_batches: 9,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct F4 {
    pub setup: F4Setup,
    pub band: (f64, f64),
    pub single_band: (f64, f64),
    pub short_inside_by_batch: Vec<f64>,
    pub long_last_third_by_batch: Vec<f64>,
    /// Per sweep batch; NaN where no loop of the sweep left the band.
    pub shortest_by_batch: Vec<f64>,
    /// Medians over batches.
    pub short_loop_inside_fraction: f64,
    pub long_loop_last_third_mean: f64,
    pub shortest_leaving_loop_m: f64,
}

pub fn f4(world: &WorldConfig, setup: F4Setup) -> Result<F4, SlamError> {
    let mut short = Vec::new();
    let mut long = Vec::new();
    let mut shortest = Vec::new();
    for b in 1..=setup.batches as u64 {
        short.push(nees_run(world, setup.short_loop_m, setup.runs, setup.laps, b)?.inside_fraction);
        long.push(nees_run(world, setup.long_loop_m, setup.runs, setup.laps, b)?.last_third_mean);
    }
    for b in 1..=setup.sweep_batches as u64 {
        let s = shortest_leaving_loop(world, setup.runs, setup.laps, b, setup.sweep)?;
        shortest.push(s.unwrap_or(f64::NAN));
    }
    Ok(F4 {
        setup,
        band: mean_chi2_band(setup.runs, 3, 0.95),
        single_band: mean_chi2_band(1, 3, 0.95),
        short_loop_inside_fraction: median(&mut short.clone()),
        long_loop_last_third_mean: median(&mut long.clone()),
        // A batch that never leaves sorts last (NaN is treated as longest).
        shortest_leaving_loop_m: median(
            &mut shortest.iter().map(|v| if v.is_nan() { f64::INFINITY } else { *v }).collect::<Vec<_>>(),
        ),
        short_inside_by_batch: short,
        long_last_third_by_batch: long,
        shortest_by_batch: shortest,
    })
}

// ---------------------------------------------------------------------------- F7

/// The three linearizations F7 compares, in the order they are reported.
pub const F7_VARIANTS: [Linearization; 3] =
    [Linearization::Standard, Linearization::FirstEstimates, Linearization::RightInvariant];

/// The JSON name of a linearization (the wasm API's spelling).
pub fn linearization_name(l: Linearization) -> &'static str {
    match l {
        Linearization::Standard => "standard",
        Linearization::FirstEstimates => "firstEstimates",
        Linearization::RightInvariant => "rightInvariant",
    }
}

/// One variant's 40-run NEES on F7's loop, as medians over batches.
#[derive(Debug, Clone, PartialEq)]
pub struct F7Variant {
    pub linearization: Linearization,
    pub last_third_mean_nees: f64,
    pub inside_fraction: f64,
    pub last_third_by_batch: Vec<f64>,
    pub inside_by_batch: Vec<f64>,
}

impl F7Variant {
    /// How far the last-third mean sits above E\[ε\] = 3.
    pub fn excess(&self) -> f64 {
        self.last_third_mean_nees - 3.0
    }
}

/// The chapter's first exit measured: the standard, first-estimates and
/// right-invariant filters on the same worlds (batch b of every variant uses the same
/// seeds, so the three see identical trajectories and noise).
#[derive(Debug, Clone, PartialEq)]
pub struct F7 {
    /// The loop every variant drives: the shortest loop at which the standard filter's
    /// mean NEES leaves the band and stays out (F4's exercise 5).
    pub loop_length_m: f64,
    pub batches: usize,
    pub band: (f64, f64),
    pub variants: Vec<F7Variant>,
    /// Exercise 8: the shortest loop of the sweep at which the invariant filter's
    /// last-third mean NEES (median over the sweep's batches) also leaves the band;
    /// infinite if no loop of the sweep did.
    pub invariant_leaving_loop_m: f64,
    /// The sweep as run: (loop length, median last-third mean NEES of the invariant filter).
    pub invariant_sweep_nees: Vec<(f64, f64)>,
    /// (from, to, step) of exercise 8's sweep.
    pub invariant_sweep: (f64, f64, f64),
}

impl F7 {
    pub fn variant(&self, l: Linearization) -> Option<&F7Variant> {
        self.variants.iter().find(|v| v.linearization == l)
    }
}

/// F7 on a loop of `loop_length_m`, over `batches` batches of `setup.runs` runs, and
/// exercise 8's sweep over `sweep_batches` batches.
pub fn f7(world: &WorldConfig, setup: F4Setup, loop_length_m: f64, sweep: (f64, f64, f64)) -> Result<F7, SlamError> {
    let mut variants = Vec::new();
    for lin in F7_VARIANTS {
        let mut last = Vec::new();
        let mut inside = Vec::new();
        for b in 1..=setup.batches as u64 {
            let run = nees_run_with(world, loop_length_m, setup.runs, setup.laps, b, lin)?;
            last.push(run.last_third_mean);
            inside.push(run.inside_fraction);
        }
        variants.push(F7Variant {
            linearization: lin,
            last_third_mean_nees: median(&mut last.clone()),
            inside_fraction: median(&mut inside.clone()),
            last_third_by_batch: last,
            inside_by_batch: inside,
        });
    }
    let band = mean_chi2_band(setup.runs, 3, 0.95);
    let (from, to, step) = sweep;
    let mut invariant_sweep_nees = Vec::new();
    let mut leaving = f64::INFINITY;
    let mut k = 0;
    while from + step * k as f64 <= to + 1e-9 {
        let length = from + step * k as f64;
        let mut last = Vec::new();
        for b in 1..=setup.sweep_batches as u64 {
            last.push(
                nees_run_with(world, length, setup.runs, setup.laps, b, Linearization::RightInvariant)?.last_third_mean,
            );
        }
        let m = median(&mut last);
        invariant_sweep_nees.push((length, m));
        if m > band.1 {
            leaving = length;
            break;
        }
        k += 1;
    }
    Ok(F7 {
        loop_length_m,
        batches: setup.batches,
        band,
        variants,
        invariant_leaving_loop_m: leaving,
        invariant_sweep_nees,
        invariant_sweep: sweep,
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

// ---------------------------------------------------------------------------- all figures

/// Monte-Carlo sizes of one evaluation of every figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureSetup {
    pub f1_seeds: usize,
    pub f2_seeds: usize,
    pub f3_seeds: usize,
    pub f4: F4Setup,
    pub f5_seeds: usize,
    pub f5_clutter_rate: f64,
    pub f5_clutter_steps: usize,
    /// Batches of F7's comparison (its own count: its pass marks are medians, and they
    /// are what the README reports, so every evaluation uses the same batches).
    pub f7_batches: usize,
    /// Exercise 8's sweep runs from F7's loop up to this length (m)…
    pub f7_sweep_to_m: f64,
    /// …in steps of this length (m).
    pub f7_sweep_step_m: f64,
}

impl Default for FigureSetup {
    /// The sizes `chapter_figures` reports.
    fn default() -> Self {
        FigureSetup {
            f1_seeds: 20,
            f2_seeds: 20,
            f3_seeds: 10,
            f4: F4Setup::default(),
            f5_seeds: 40,
            f5_clutter_rate: 0.5,
            f5_clutter_steps: 500,
            f7_batches: 20,
            f7_sweep_to_m: 60.0,
            f7_sweep_step_m: 4.0,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Figures {
    /// The world every figure ran on.
    pub world: WorldConfig,
    pub f1: F1,
    pub f2: F2,
    pub f3: F3,
    pub f4: F4,
    pub f5: F5,
    pub f6: F6,
    pub f7: F7,
}

/// Every figure on `world` (the chapter's apartment by default); `clock` (ms) times F6.
pub fn compute(world: &WorldConfig, setup: &FigureSetup, clock: &mut dyn FnMut() -> f64) -> Result<Figures, SlamError> {
    let f4 = f4(world, setup.f4)?;
    // F7 drives the loop at which the standard filter first leaves the band.
    let leaving = f4.shortest_leaving_loop_m;
    let at = if leaving.is_finite() { leaving } else { setup.f4.long_loop_m };
    let f7_setup = F4Setup { batches: setup.f7_batches, ..setup.f4 };
    let f7 = f7(world, f7_setup, at, (at + setup.f7_sweep_step_m, setup.f7_sweep_to_m, setup.f7_sweep_step_m))?;
    Ok(Figures {
        world: world.clone(),
        f1: f1(world, setup.f1_seeds)?,
        f2: f2(world, setup.f2_seeds)?,
        f3: f3(world, setup.f3_seeds)?,
        f4,
        f5: f5(world, setup.f5_seeds, &F5_GATES, setup.f5_clutter_rate, setup.f5_clutter_steps)?,
        f6: f6(&F6_COUNTS, clock)?,
        f7,
    })
}

/// One line of the figure table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub figure: &'static str,
    pub quantity: String,
    pub chapter: String,
    pub ours: String,
    pub target: String,
    pub pass: bool,
}

fn argmax(v: &[f64]) -> Option<usize> {
    (0..v.len()).max_by(|&a, &b| v[a].total_cmp(&v[b]))
}

fn fmt_list(v: &[f64], digits: usize) -> String {
    v.iter().map(|x| format!("{x:.digits$}")).collect::<Vec<_>>().join(", ")
}

impl Figures {
    /// The table: each figure's chapter value, ours, the target and whether we meet it.
    pub fn rows(&self) -> Vec<Row> {
        let row = |figure, quantity: &str, chapter: &str, ours: String, target: &str, pass| Row {
            figure,
            quantity: quantity.to_string(),
            chapter: chapter.to_string(),
            ours,
            target: target.to_string(),
            pass,
        };
        let (f1, f2, f3, f4, f5, f6) = (&self.f1, &self.f2, &self.f3, &self.f4, &self.f5, &self.f6);
        let mut rows = vec![
            row(
                "F1",
                "honest claimed map σ after one lap (m)",
                "0.15",
                format!("{:.3}", f1.honest_claim_m),
                "[0.10, 0.22]",
                (0.10..=0.22).contains(&f1.honest_claim_m),
            ),
            row(
                "F1",
                "honest map RMSE / claimed σ",
                "0.36 / 0.15 = 2.4",
                format!("{:.3} / {:.3} = {:.2}", f1.honest_rmse_m, f1.honest_claim_m, f1.honest_ratio()),
                "[0.8, 3.0]",
                (0.8..=3.0).contains(&f1.honest_ratio()),
            ),
            row(
                "F1",
                "diagonal-only claimed map σ (m)",
                "0.006",
                format!("{:.4}", f1.ablated_claim_m),
                "< 0.02",
                f1.ablated_claim_m < 0.02,
            ),
            row(
                "F1",
                "diagonal-only map RMSE / claimed σ",
                "0.6 / 0.006 ≈ 100",
                format!("{:.3} / {:.4} = {:.1}", f1.ablated_rmse_m, f1.ablated_claim_m, f1.ablated_ratio()),
                "> 15",
                f1.ablated_ratio() > 15.0,
            ),
            row(
                "F2",
                "west landmarks' σ per coordinate after two laps (m)",
                "0.053",
                format!("{:.3}–{:.3}", f2.west_sigma_min_m, f2.west_sigma_max_m),
                "each in [0.050, 0.070]",
                f2.west_sigma_min_m >= 0.050 && f2.west_sigma_max_m <= 0.070,
            ),
            row(
                "F2",
                "east landmarks' cross-corridor σ after two laps (m)",
                "0.25–0.3",
                format!("{:.3}", f2.east_cross_sigma_m),
                "[0.20, 0.32]",
                (0.20..=0.32).contains(&f2.east_cross_sigma_m),
            ),
            row(
                "F3",
                "pose-σ collapse at loop closure (median of 10 seeds)",
                "≈ 5",
                format!("{:.2}", f3.collapse_factor),
                "≥ 3.5",
                f3.collapse_factor >= 3.5,
            ),
            row(
                "F4",
                "40-run 95% NEES band",
                "[2.29, 3.81]",
                format!("[{:.3}, {:.3}]", f4.band.0, f4.band.1),
                "χ² quantiles [2.289, 3.805]",
                (f4.band.0 - 2.289).abs() < 1e-3 && (f4.band.1 - 3.805).abs() < 1e-3,
            ),
            row(
                "F4",
                "4 m loop: fraction of steps inside the band",
                "inside",
                format!("{:.3}", f4.short_loop_inside_fraction),
                "≥ 0.95",
                f4.short_loop_inside_fraction >= 0.95,
            ),
            row(
                "F4",
                "30 m loop: mean NEES over the last third",
                "outside",
                format!("{:.2}", f4.long_loop_last_third_mean),
                "> 3.805",
                f4.long_loop_last_third_mean > f4.band.1,
            ),
            row(
                "F4",
                "shortest loop that leaves the band and stays out (m)",
                "exercise 5",
                format!("{}", f4.shortest_leaving_loop_m),
                "between the 4 m and 30 m loops",
                f4.shortest_leaving_loop_m > f4.setup.short_loop_m
                    && f4.shortest_leaving_loop_m <= f4.setup.long_loop_m,
            ),
        ];
        let dup_max = argmax(&f5.duplicates_by_gate);
        let wrong_max = argmax(&f5.wrong_associations_by_gate);
        rows.push(row(
            "F5",
            &format!("duplicates after 3 laps, gates {}", fmt_list(&f5.gates, 2)),
            "highest at the smallest gate",
            fmt_list(&f5.duplicates_by_gate, 2),
            "maximum at γ = 3.0",
            dup_max == Some(0),
        ));
        rows.push(row(
            "F5",
            &format!("wrong associations in 3 laps, gates {}", fmt_list(&f5.gates, 2)),
            "highest at the largest gate",
            fmt_list(&f5.wrong_associations_by_gate, 1),
            "maximum at γ = 20",
            wrong_max == Some(f5.gates.len() - 1),
        ));
        let ratio = f5.false_landmarks_without_provisional / f5.false_landmarks_with_provisional.max(f64::MIN_POSITIVE);
        rows.push(row(
            "F5",
            &format!(
                "false landmarks after {} steps at clutter {}: with / without provisional list",
                f5.clutter_steps, f5.clutter_rate
            ),
            "exercise 7",
            format!(
                "{:.2} / {:.2} ({:.1}× fewer)",
                f5.false_landmarks_with_provisional, f5.false_landmarks_without_provisional, ratio
            ),
            "≥ 5× fewer with",
            f5.false_landmarks_with_provisional * 5.0 <= f5.false_landmarks_without_provisional,
        ));
        let exact = f6.points.iter().all(|p| p.entries_per_update == ((3 + 2 * p.landmarks) as u64).pow(2));
        let updates: Vec<String> =
            f6.points.iter().map(|p| format!("N={}: {}", p.landmarks, p.entries_per_update)).collect();
        rows.push(row("F6", "Σ entries per observation update", "(3+2N)²", updates.join(", "), "= (3+2N)²", exact));
        let linear = f6.points.windows(3).all(|w| {
            // Collinear in (N, entries): equal slopes between consecutive points.
            let s = |a: &ScalingPoint, b: &ScalingPoint| {
                (b.entries_per_prediction as f64 - a.entries_per_prediction as f64)
                    / (b.landmarks as f64 - a.landmarks as f64)
            };
            s(&w[0], &w[1]) == s(&w[1], &w[2])
        }) && f6.points.len() >= 3;
        let preds: Vec<String> =
            f6.points.iter().map(|p| format!("N={}: {}", p.landmarks, p.entries_per_prediction)).collect();
        rows.push(row("F6", "Σ entries per prediction", "Θ(N)", preds.join(", "), "linear in N", linear));
        let f7 = &self.f7;
        if let (Some(std), Some(fej), Some(inv)) = (
            f7.variant(Linearization::Standard),
            f7.variant(Linearization::FirstEstimates),
            f7.variant(Linearization::RightInvariant),
        ) {
            let at = format!("{} m loop", f7.loop_length_m);
            rows.push(row(
                "F7",
                &format!("{at}: last-third mean NEES, standard / FEJ / invariant"),
                "the first exit",
                format!(
                    "{:.2} / {:.2} / {:.2}",
                    std.last_third_mean_nees, fej.last_third_mean_nees, inv.last_third_mean_nees
                ),
                "standard > 3.805 (leaves the band)",
                std.last_third_mean_nees > f7.band.1,
            ));
            rows.push(row(
                "F7",
                &format!("{at}: right-invariant, fraction of steps inside the band"),
                "helps a great deal",
                format!("{:.3} (standard {:.3})", inv.inside_fraction, std.inside_fraction),
                "≥ 0.90",
                inv.inside_fraction >= 0.90,
            ));
            rows.push(row(
                "F7",
                &format!("{at}: first estimates, excess of the last-third mean over 3"),
                "helps a great deal",
                format!(
                    "{:.2} vs standard {:.2} (ratio {:.2})",
                    fej.excess(),
                    std.excess(),
                    fej.excess() / std.excess()
                ),
                "≤ ½ of the standard filter's",
                fej.excess() <= 0.5 * std.excess(),
            ));
            rows.push(row(
                "F7",
                "exercise 8: shortest loop at which the invariant filter's last-third mean leaves too (m)",
                "the residue",
                if f7.invariant_leaving_loop_m.is_finite() {
                    format!("{}", f7.invariant_leaving_loop_m)
                } else {
                    format!("none up to {} m", f7.invariant_sweep.1)
                },
                "reported (longer than F7's loop)",
                f7.invariant_leaving_loop_m > f7.loop_length_m || f7.invariant_leaving_loop_m.is_nan(),
            ));
        }
        rows
    }

    pub fn all_pass(&self) -> bool {
        self.rows().iter().all(|r| r.pass)
    }

    /// One JSON object with keys F1…F7 (the numbers) and `rows` (the table).
    pub fn to_json(&self) -> String {
        let (f1, f2, f3, f4, f5, f6) = (&self.f1, &self.f2, &self.f3, &self.f4, &self.f5, &self.f6);
        let mut j = Json::default();
        j.open();
        j.key("F1");
        j.open();
        j.num("honest_claim_m", f1.honest_claim_m);
        j.num("honest_rmse_m", f1.honest_rmse_m);
        j.num("honest_ratio", f1.honest_ratio());
        j.num("ablated_claim_m", f1.ablated_claim_m);
        j.num("ablated_rmse_m", f1.ablated_rmse_m);
        j.num("ablated_ratio", f1.ablated_ratio());
        j.num("seeds", f1.seeds as f64);
        j.num("steps", f1.steps as f64);
        j.close();
        j.key("F2");
        j.open();
        j.num("west_sigma_m", f2.west_sigma_m);
        j.num("west_sigma_min_m", f2.west_sigma_min_m);
        j.num("west_sigma_max_m", f2.west_sigma_max_m);
        j.num("east_cross_sigma_m", f2.east_cross_sigma_m);
        j.nums("west_sigma_x_m", &f2.west.iter().map(|w| w.1).collect::<Vec<_>>());
        j.nums("west_sigma_y_m", &f2.west.iter().map(|w| w.2).collect::<Vec<_>>());
        j.nums("east_sigma_y_m", &f2.east.iter().map(|e| e.1).collect::<Vec<_>>());
        j.num("seeds", f2.seeds as f64);
        j.num("steps", f2.steps as f64);
        j.close();
        j.key("F3");
        j.open();
        j.num("collapse_factor", f3.collapse_factor);
        j.nums("factors", &f3.factors);
        j.nums("closure_steps", &f3.closure_steps.iter().map(|&s| s as f64).collect::<Vec<_>>());
        j.num("seeds", f3.seeds as f64);
        j.close();
        j.key("F4");
        j.open();
        j.nums("band", &[f4.band.0, f4.band.1]);
        j.nums("single_band", &[f4.single_band.0, f4.single_band.1]);
        j.num("runs", f4.setup.runs as f64);
        j.num("laps", f4.setup.laps);
        j.num("batches", f4.setup.batches as f64);
        j.num("short_loop_m", f4.setup.short_loop_m);
        j.num("short_loop_inside_fraction", f4.short_loop_inside_fraction);
        j.nums("short_loop_inside_fraction_by_batch", &f4.short_inside_by_batch);
        j.num("long_loop_m", f4.setup.long_loop_m);
        j.num("long_loop_last_third_mean", f4.long_loop_last_third_mean);
        j.nums("long_loop_last_third_mean_by_batch", &f4.long_last_third_by_batch);
        j.num("shortest_leaving_loop_m", f4.shortest_leaving_loop_m);
        j.nums("shortest_leaving_loop_m_by_batch", &f4.shortest_by_batch);
        j.close();
        j.key("F5");
        j.open();
        j.nums("gates", &f5.gates);
        j.num("new_over_gate", PoisonedConfig::default().new_over_gate);
        j.nums("duplicates_by_gate", &f5.duplicates_by_gate);
        j.nums("wrong_associations_by_gate", &f5.wrong_associations_by_gate);
        j.num("laps", f5.laps);
        j.num("clutter_rate", f5.clutter_rate);
        j.num("clutter_steps", f5.clutter_steps as f64);
        j.num("false_landmarks_with_provisional", f5.false_landmarks_with_provisional);
        j.num("false_landmarks_without_provisional", f5.false_landmarks_without_provisional);
        j.num("seeds", f5.seeds as f64);
        j.close();
        j.key("F7");
        j.open();
        let f7 = &self.f7;
        j.num("loop_length_m", f7.loop_length_m);
        j.num("batches", f7.batches as f64);
        j.nums("band", &[f7.band.0, f7.band.1]);
        for v in &f7.variants {
            j.key(linearization_name(v.linearization));
            j.open();
            j.num("last_third_mean_nees", v.last_third_mean_nees);
            j.num("inside_fraction", v.inside_fraction);
            j.nums("last_third_mean_nees_by_batch", &v.last_third_by_batch);
            j.nums("inside_fraction_by_batch", &v.inside_by_batch);
            j.close();
        }
        j.num("invariant_leaving_loop_m", f7.invariant_leaving_loop_m);
        j.nums("invariant_sweep_loop_m", &f7.invariant_sweep_nees.iter().map(|p| p.0).collect::<Vec<_>>());
        j.nums("invariant_sweep_last_third_mean", &f7.invariant_sweep_nees.iter().map(|p| p.1).collect::<Vec<_>>());
        j.nums("invariant_sweep_m", &[f7.invariant_sweep.0, f7.invariant_sweep.1, f7.invariant_sweep.2]);
        j.close();
        j.key("F6");
        j.open();
        j.nums("landmarks", &f6.points.iter().map(|p| p.landmarks as f64).collect::<Vec<_>>());
        j.nums("entries_per_update", &f6.points.iter().map(|p| p.entries_per_update as f64).collect::<Vec<_>>());
        j.nums(
            "entries_per_prediction",
            &f6.points.iter().map(|p| p.entries_per_prediction as f64).collect::<Vec<_>>(),
        );
        j.nums("ms_per_update", &f6.points.iter().map(|p| p.ms_per_update).collect::<Vec<_>>());
        j.close();
        let w = &self.world;
        j.key("world");
        j.open();
        j.num("straight_length_m", w.straight_length_m);
        j.num("turn_radius_m", w.turn_radius_m);
        j.num("lap_length_m", w.lap_length_m());
        j.num("steps_per_lap", w.steps_per_lap() as f64);
        j.num("speed", w.speed);
        j.num("dt", w.dt);
        j.num("max_range_m", w.sensor.max_range);
        j.num("field_of_view_deg", w.sensor.field_of_view.to_degrees());
        j.num("along_track", w.noise.along_track);
        j.num("cross_track", w.noise.cross_track);
        j.num("heading_per_metre", w.noise.heading_per_metre);
        j.num("heading_per_radian", w.noise.heading_per_radian);
        j.num("sigma_r", w.noise.sigma_r);
        j.num("sigma_phi", w.noise.sigma_phi);
        j.nums("initial_sigma", &w.initial_sigma);
        j.key("beacons");
        j.out.push('[');
        for (i, b) in w.beacons.iter().enumerate() {
            if i > 0 {
                j.out.push(',');
            }
            j.out.push('[');
            j.value(b[0]);
            j.out.push(',');
            j.value(b[1]);
            j.out.push(']');
        }
        j.out.push(']');
        j.close();
        j.key("rows");
        j.out.push('[');
        for (i, r) in self.rows().iter().enumerate() {
            if i > 0 {
                j.out.push(',');
            }
            j.first = true;
            j.open();
            j.text("figure", r.figure);
            j.text("quantity", &r.quantity);
            j.text("chapter", &r.chapter);
            j.text("ours", &r.ours);
            j.text("target", &r.target);
            j.key("pass");
            j.out.push_str(if r.pass { "true" } else { "false" });
            j.close();
        }
        j.out.push(']');
        j.first = false;
        j.key("all_pass");
        j.out.push_str(if self.all_pass() { "true" } else { "false" });
        j.close();
        j.out
    }
}

/// A minimal JSON writer: objects, numbers (NaN and ±∞ as null), strings.
#[derive(Default)]
struct Json {
    out: String,
    first: bool,
}

impl Json {
    fn open(&mut self) {
        self.out.push('{');
        self.first = true;
    }
    fn close(&mut self) {
        self.out.push('}');
        self.first = false;
    }
    fn key(&mut self, k: &str) {
        if !self.first {
            self.out.push(',');
        }
        self.first = false;
        self.string(k);
        self.out.push(':');
    }
    fn string(&mut self, s: &str) {
        self.out.push('"');
        for c in s.chars() {
            match c {
                '"' => self.out.push_str("\\\""),
                '\\' => self.out.push_str("\\\\"),
                c if (c as u32) < 0x20 => self.out.push_str(&format!("\\u{:04x}", c as u32)),
                c => self.out.push(c),
            }
        }
        self.out.push('"');
    }
    fn value(&mut self, v: f64) {
        if v.is_finite() {
            // Rust's shortest round-trip representation; integers print without ".0".
            self.out.push_str(&format!("{v}"));
        } else {
            self.out.push_str("null");
        }
    }
    fn num(&mut self, k: &str, v: f64) {
        self.key(k);
        self.value(v);
    }
    fn nums(&mut self, k: &str, v: &[f64]) {
        self.key(k);
        self.out.push('[');
        for (i, x) in v.iter().enumerate() {
            if i > 0 {
                self.out.push(',');
            }
            self.value(*x);
        }
        self.out.push(']');
    }
    fn text(&mut self, k: &str, v: &str) {
        self.key(k);
        self.string(v);
    }
}
