//! w14.2, the NEES lab: M independent runs of the loop lab (known correspondences, no
//! ablation) at one loop length, and the mean pose NEES per step against its χ² band.
//!
//! The runs advance in lockstep — time step t of every run before t + 1 of any — so the
//! mean of a completed step is final at once and a page can draw the curve as it grows,
//! in chunks of any size ([`NeesLab::advance`]).
//!
//! Exercise 5's readings of a curve are computed here, once, by one rule ([`NeesStats`]):
//! the mean NEES *leaves the band and stays out* when every step of the last third of the
//! steps lies outside the band — the rule the figure table's F4 applies.

use crate::filter::consistency::{inside_fraction, mean_chi2_band};
use crate::filter::{Config, Feature, Linearization, SlamError};
use crate::labs::{filter_config, run_seed};
use crate::sim::{Simulator, WorldConfig};
use crate::EkfSlam;
use serde::Serialize;

/// Most runs a NEES lab accepts.
pub const MAX_RUNS: usize = 10_000;
/// Most laps a NEES lab accepts.
pub const MAX_LAPS: f64 = 1000.0;

/// The NEES lab's setup. `Default` is the chapter's: 40 runs of 2 laps of the apartment,
/// 95 % bands, the textbook linearization.
#[derive(Debug, Clone, PartialEq)]
pub struct NeesConfig {
    /// The world of every run; its `straight_length_m` is the loop length.
    pub world: WorldConfig,
    /// M, the number of Monte-Carlo runs.
    pub runs: usize,
    /// Laps each run drives.
    pub laps: f64,
    /// Run i uses `run_seed(seed, i)`.
    pub seed: u64,
    /// Probability of the acceptance bands.
    pub probability: f64,
    /// Where every run's filter linearizes: the textbook EKF, or one of the chapter's
    /// remedies for its overconfidence (first-estimates Jacobians, the invariant EKF).
    pub linearization: Linearization,
}

impl NeesConfig {
    /// Checks every field as [`NeesLab::new`] does, without building anything.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] for `runs` outside 1..=[`MAX_RUNS`], `laps` outside
    /// (0, [`MAX_LAPS`]], a `probability` outside (0, 1), or an invalid world.
    pub fn validate(&self) -> Result<(), SlamError> {
        self.world.validate()?;
        check_runs(self.runs)?;
        if !(self.laps.is_finite() && self.laps > 0.0 && self.laps <= MAX_LAPS) {
            return Err(SlamError::InvalidConfig {
                field: "laps",
                reason: format!("must be in (0, {MAX_LAPS}], got {}", self.laps),
            });
        }
        check_probability(self.probability)
    }

    /// Time steps each run takes: ⌈laps × steps per lap⌉.
    pub fn steps_per_run(&self) -> usize {
        libm::ceil(self.laps * self.world.steps_per_lap() as f64) as usize
    }
}

impl Default for NeesConfig {
    fn default() -> Self {
        NeesConfig {
            world: WorldConfig::default(),
            runs: 40,
            laps: 2.0,
            seed: 1,
            probability: 0.95,
            linearization: Linearization::Standard,
        }
    }
}

/// The two-sided acceptance band, with probability `probability`, of the mean of `runs`
/// independent pose NEES values (χ²(3) each): `[χ²_{3M}((1 − p)/2), χ²_{3M}((1 + p)/2)] / M`.
///
/// # Errors
/// [`SlamError::InvalidConfig`] for `runs` outside 1..=[`MAX_RUNS`] or a `probability`
/// outside (0, 1).
pub fn nees_band(runs: usize, probability: f64) -> Result<(f64, f64), SlamError> {
    check_runs(runs)?;
    check_probability(probability)?;
    Ok(mean_chi2_band(runs, 3, probability))
}

/// Smallest width fraction [`runs_for_band_fraction`] accepts.
pub const MIN_BAND_FRACTION: f64 = 0.05;

/// The fewest runs M′ ≥ `runs` whose band ([`nees_band`], same probability) is at most
/// `fraction` times as wide as the band of `runs` runs — exercise 5's "how many runs for a
/// band of half the width" with `fraction = 0.5`. The width shrinks about as 1/√M, so M′
/// is near `runs / fraction²`; the χ² quantiles decide the exact count.
///
/// # Errors
/// [`SlamError::InvalidConfig`] for `runs` outside 1..=[`MAX_RUNS`], a `probability`
/// outside (0, 1), or a `fraction` outside [[`MIN_BAND_FRACTION`], 1].
pub fn runs_for_band_fraction(runs: usize, probability: f64, fraction: f64) -> Result<usize, SlamError> {
    check_runs(runs)?;
    check_probability(probability)?;
    if !(fraction.is_finite() && (MIN_BAND_FRACTION..=1.0).contains(&fraction)) {
        return Err(SlamError::InvalidConfig {
            field: "fraction",
            reason: format!("must be in [{MIN_BAND_FRACTION}, 1], got {fraction}"),
        });
    }
    let width = |m: usize| {
        let (lo, hi) = mean_chi2_band(m, 3, probability);
        hi - lo
    };
    let target = fraction * width(runs);
    // The width falls with M: double until it is narrow enough, then bisect.
    let (mut lo, mut hi) = (runs, runs);
    while width(hi) > target {
        lo = hi;
        hi *= 2;
    }
    if hi == runs {
        return Ok(runs);
    }
    // Invariant: width(lo) > target ≥ width(hi).
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if width(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(hi)
}

fn check_runs(runs: usize) -> Result<(), SlamError> {
    if runs == 0 || runs > MAX_RUNS {
        return Err(SlamError::InvalidConfig {
            field: "runs",
            reason: format!("must be in 1..={MAX_RUNS}, got {runs}"),
        });
    }
    Ok(())
}

fn check_probability(p: f64) -> Result<(), SlamError> {
    if !(p.is_finite() && p > 0.0 && p < 1.0) {
        return Err(SlamError::InvalidConfig { field: "probability", reason: format!("must be in (0, 1), got {p}") });
    }
    Ok(())
}

/// A value is inside a band [lo, hi] when lo ≤ v ≤ hi, outside when v < lo or v > hi (a
/// NaN — a run the filter refused — is neither).
fn outside(v: f64, band: (f64, f64)) -> bool {
    v < band.0 || v > band.1
}

/// What exercise 5 reads off a mean-NEES curve (and a single run's curve), by one rule.
/// Serialized camelCase, `lastInsideStep` absent when no step was inside.
///
/// The *last third* of n steps is the last ⌊n/3⌋ of them. The mean **stays out** when the
/// last third is not empty and every one of its steps lies outside the band; then the
/// last step inside (if any) comes before the last third. Steps are numbered from 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct NeesStats {
    /// Fraction of the steps whose mean lies inside the M-run band (0 for no steps).
    pub inside_fraction: f64,
    /// Mean of the mean NEES over every step (NaN for no steps).
    pub overall_mean: f64,
    /// Mean of the mean NEES over the last third (NaN under three steps).
    pub last_third_mean: f64,
    /// Every step of the last third outside the M-run band (false under three steps).
    pub stays_out: bool,
    /// The last step (from 1) whose mean lies inside the M-run band; `None` if none did.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", ts(optional))]
    pub last_inside_step: Option<usize>,
    /// Fraction of run 1's steps whose NEES lies inside the single-run band.
    pub single_inside_fraction: f64,
    /// Fraction of run 1's steps whose NEES lies inside the M-run band (what a reader who
    /// holds one run against the mean's band would see).
    pub single_inside_mean_band: f64,
}

/// Where the *last third* of `n` steps begins: the index (from 0) of the first of the
/// last ⌊n/3⌋ steps, `n − ⌊n/3⌋` (`n` itself under three steps: the last third is empty).
pub fn last_third_start(n: usize) -> usize {
    n - n / 3
}

impl NeesStats {
    /// The statistics of `mean` (the M-run mean per step) against `band`, and of `single`
    /// (run 1 per step) against `single_band` and `band`.
    pub fn of(mean: &[f64], single: &[f64], band: (f64, f64), single_band: (f64, f64)) -> NeesStats {
        let third = &mean[last_third_start(mean.len())..];
        NeesStats {
            inside_fraction: inside_fraction(mean, band),
            overall_mean: crate::stats::mean(mean),
            last_third_mean: crate::stats::mean(third),
            stays_out: !third.is_empty() && third.iter().all(|&v| outside(v, band)),
            last_inside_step: mean.iter().rposition(|&v| v >= band.0 && v <= band.1).map(|i| i + 1),
            single_inside_fraction: inside_fraction(single, single_band),
            single_inside_mean_band: inside_fraction(single, band),
        }
    }
}

/// The Monte Carlo after a call to [`NeesLab::step`]. Serialized camelCase, `lastInsideStep`
/// absent when no step was inside. The statistics are those of [`NeesStats`], over the
/// steps completed so far (final once the lab is done).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct NeesSnapshot {
    /// Time steps completed by every run.
    pub steps_done: usize,
    /// Time steps each run takes in all.
    pub steps_per_run: usize,
    /// Run-steps done over run-steps in total.
    pub progress: f64,
    /// Mean NEES over the runs at the last completed step (NaN before the first).
    pub mean_nees: f64,
    /// Run 0's NEES at its last step (NaN before the first).
    pub single_nees: f64,
    /// The band for the mean of M runs.
    pub band: [f64; 2],
    /// The band for a single run.
    pub single_band: [f64; 2],
    /// The statistics of the completed steps against `band` (the mean) and `single_band`
    /// (run 1), [`NeesStats`]: serialized flat, as this struct's own fields.
    #[serde(flatten)]
    pub stats: NeesStats,
    /// The fewest runs whose band is at most half as wide as `band`
    /// ([`runs_for_band_fraction`] with 0.5).
    pub runs_for_half_band: usize,
}

/// One of the Monte Carlo's runs: its true world and its filter. Run i depends on the
/// config and i alone, so a run can be driven anywhere ([`super::nees_runs`] drives each
/// as a cell of its own) and give the same NEES, step for step.
#[derive(Debug, Clone)]
pub(crate) struct Run {
    sim: Simulator,
    filter: EkfSlam,
}

impl Run {
    /// Run `i` of `config` at its start: the world seeded by [`run_seed`]`(seed, i)` and a
    /// filter with an empty map, linearized as the config says.
    ///
    /// # Errors
    /// The filter's or the world's [`SlamError`] for a config that fails to validate.
    pub(crate) fn new(config: &NeesConfig, i: usize) -> Result<Run, SlamError> {
        let filter = EkfSlam::new(Config { linearization: config.linearization, ..filter_config(&config.world) })?;
        Ok(Run { sim: Simulator::new(config.world.clone(), run_seed(config.seed, i))?, filter })
    }

    /// One frame; returns its pose NEES (NaN if the filter refused it or Σxx is not
    /// positive definite — a NaN mean is visible rather than hidden). `features` is
    /// scratch space.
    pub(crate) fn step(&mut self, features: &mut Vec<Feature>) -> f64 {
        let frame = self.sim.step();
        features.clear();
        features.extend(
            frame.detections.iter().filter_map(|d| d.beacon.map(|b| Feature::known(d.range, d.bearing, b as u32))),
        );
        if self.filter.predict(frame.v, frame.omega, frame.dt).is_err() || self.filter.observe(features).is_err() {
            return f64::NAN;
        }
        self.filter.nees(&self.sim.true_pose()).unwrap_or(f64::NAN)
    }
}

/// The bands of a config's M-run mean and of one run, and the runs a band of half the
/// width needs: what every summary of its Monte Carlo states beside the curves.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bands {
    pub band: (f64, f64),
    pub single_band: (f64, f64),
    pub runs_for_half_band: usize,
}

impl Bands {
    /// The bands of `config` (validated).
    ///
    /// # Errors
    /// As [`runs_for_band_fraction`].
    pub(crate) fn of(config: &NeesConfig) -> Result<Bands, SlamError> {
        let p = config.probability;
        Ok(Bands {
            band: mean_chi2_band(config.runs, 3, p),
            single_band: mean_chi2_band(1, 3, p),
            runs_for_half_band: runs_for_band_fraction(config.runs, p, 0.5)?,
        })
    }

    /// The summary of a Monte Carlo with `mean` (the M-run mean per completed step) and
    /// `single` (run 0 per step) after `steps_done` of `steps_per_run` steps, `progress`
    /// of its run-steps done.
    pub(crate) fn snapshot(
        &self,
        steps_done: usize,
        steps_per_run: usize,
        progress: f64,
        mean: &[f64],
        single: &[f64],
    ) -> NeesSnapshot {
        NeesSnapshot {
            steps_done,
            steps_per_run,
            progress,
            mean_nees: mean.last().copied().unwrap_or(f64::NAN),
            single_nees: single.last().copied().unwrap_or(f64::NAN),
            band: [self.band.0, self.band.1],
            single_band: [self.single_band.0, self.single_band.1],
            stats: NeesStats::of(mean, single, self.band, self.single_band),
            runs_for_half_band: self.runs_for_half_band,
        }
    }
}

/// w14.2, Monte-Carlo NEES: M independent runs of the loop (known correspondences), and
/// the mean pose NEES per time step against its χ² acceptance band.
#[derive(Debug, Clone)]
pub struct NeesLab {
    config: NeesConfig,
    runs: Vec<Run>,
    steps_per_run: usize,
    /// The next run-step: time step `t` of run `r`.
    t: usize,
    r: usize,
    /// Σ of NEES over the runs done at step t.
    partial: f64,
    mean: Vec<f64>,
    single: Vec<f64>,
    bands: Bands,
    features: Vec<Feature>,
}

impl NeesLab {
    /// M worlds at their seeded starts (run i's seed is [`run_seed`]`(seed, i)`) and M
    /// copies of one filter with an empty map.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] for `runs` outside 1..=[`MAX_RUNS`], `laps` outside
    /// (0, [`MAX_LAPS`]], a `probability` outside (0, 1), or an invalid world; nothing is
    /// built.
    pub fn new(config: NeesConfig) -> Result<Self, SlamError> {
        config.validate()?;
        let mut runs = Vec::with_capacity(config.runs);
        for i in 0..config.runs {
            runs.push(Run::new(&config, i)?);
        }
        let steps_per_run = config.steps_per_run();
        Ok(NeesLab {
            bands: Bands::of(&config)?,
            mean: Vec::with_capacity(steps_per_run),
            single: Vec::with_capacity(steps_per_run),
            steps_per_run,
            runs,
            t: 0,
            r: 0,
            partial: 0.0,
            features: Vec::new(),
            config,
        })
    }

    /// The lab's setup.
    pub fn config(&self) -> &NeesConfig {
        &self.config
    }
    /// Time steps each run takes: ⌈laps × steps per lap⌉.
    pub fn steps_per_run(&self) -> usize {
        self.steps_per_run
    }
    /// Mean NEES over the runs, one value per completed time step.
    pub fn mean_nees(&self) -> &[f64] {
        &self.mean
    }
    /// Run 0's NEES, one value per step it has done.
    pub fn single_run_nees(&self) -> &[f64] {
        &self.single
    }
    /// The two-sided band for the mean of M χ²(3) values.
    pub fn band(&self) -> (f64, f64) {
        self.bands.band
    }
    /// The band for a single χ²(3) value.
    pub fn single_band(&self) -> (f64, f64) {
        self.bands.single_band
    }
    /// Every run has done every step.
    pub fn is_done(&self) -> bool {
        self.t >= self.steps_per_run
    }
    /// Run-steps still to do.
    pub fn remaining_run_steps(&self) -> usize {
        (self.steps_per_run * self.runs.len()).saturating_sub(self.t * self.runs.len() + self.r)
    }
    /// What exercise 5 reads off the curves so far ([`NeesStats`]).
    pub fn stats(&self) -> NeesStats {
        NeesStats::of(&self.mean, &self.single, self.bands.band, self.bands.single_band)
    }
    /// Run-steps done over run-steps in total, in [0, 1].
    pub fn progress(&self) -> f64 {
        let total = (self.steps_per_run * self.runs.len()) as f64;
        ((self.t * self.runs.len() + self.r) as f64 / total).min(1.0)
    }
    /// Run 0's filter.
    pub fn filter(&self) -> &EkfSlam {
        &self.runs[0].filter
    }
    /// Run `run`'s filter; `None` when `run ≥ runs`.
    pub fn run_filter(&self, run: usize) -> Option<&EkfSlam> {
        self.runs.get(run).map(|r| &r.filter)
    }
    /// Run `run`'s true world; `None` when `run ≥ runs`.
    pub fn run_world(&self, run: usize) -> Option<&Simulator> {
        self.runs.get(run).map(|r| &r.sim)
    }

    /// Does up to `budget_steps` run-steps (one frame of one run each) and returns the
    /// progress fraction.
    pub fn advance(&mut self, budget_steps: usize) -> f64 {
        for _ in 0..budget_steps {
            if self.is_done() {
                break;
            }
            let nees = self.runs[self.r].step(&mut self.features);
            if self.r == 0 {
                self.single.push(nees);
            }
            self.partial += nees;
            self.r += 1;
            if self.r == self.runs.len() {
                self.mean.push(self.partial / self.runs.len() as f64);
                self.partial = 0.0;
                self.r = 0;
                self.t += 1;
            }
        }
        self.progress()
    }

    /// Completes k more time steps of every run (or finishes the runs).
    pub fn step(&mut self, k: usize) -> NeesSnapshot {
        let target = self.t.saturating_add(k).min(self.steps_per_run);
        let budget = (target * self.runs.len()).saturating_sub(self.t * self.runs.len() + self.r);
        self.advance(budget);
        self.snapshot()
    }

    /// The current summary, without advancing.
    pub fn snapshot(&self) -> NeesSnapshot {
        self.bands.snapshot(self.t, self.steps_per_run, self.progress(), &self.mean, &self.single)
    }
}
