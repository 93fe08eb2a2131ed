//! Exercise 5 over loop lengths: batches of M-run NEES Monte Carlos at every loop length
//! of a sweep, each batch read by [`NeesStats`]' one rule, so the shortest loop whose
//! mean NEES *leaves the band and stays out* is read off a curve (the last-third mean
//! against loop length, with its spread over batches) rather than off one draw.
//!
//! Batch b of every loop length uses base seed `first_seed + b` (run i of it
//! `run_seed(first_seed + b, i)`), so the batches are the figure table's: its F4 sweep
//! and F7's exercise-8 sweep are this sweep, stopped early ([`SweepStop`]).

use serde::{Deserialize, Serialize};

use crate::filter::consistency::mean_chi2_band;
use crate::filter::Linearization;
use crate::labs::chunked::{chunked_runner, slowest_first, Cell, Plan, Stepper};
use crate::labs::{NeesConfig, NeesLab, NeesStats};
use crate::sim::WorldConfig;
use crate::stats::median_in_place;
use crate::SlamError;

/// Most batches a sweep runs per loop length.
pub const MAX_SWEEP_BATCHES: usize = 100;
/// Most loop lengths a sweep holds.
pub const MAX_SWEEP_LENGTHS: usize = 200;

/// A sweep of loop lengths `from_m, from_m + step_m, …` up to `to_m` (inclusive, to
/// within 1 nm).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LoopSweep {
    /// The first loop length (m).
    pub from_m: f64,
    /// The last loop length the sweep may reach (m).
    pub to_m: f64,
    /// The spacing (m); a spacing that is not positive sweeps `from_m` alone.
    pub step_m: f64,
}

impl LoopSweep {
    /// The loop lengths of the sweep, in order: `from_m + k step_m` (computed from k, so
    /// no rounding accumulates).
    pub fn lengths(&self) -> impl Iterator<Item = f64> {
        let LoopSweep { from_m, to_m, step_m } = *self;
        let count = if step_m > 0.0 { usize::MAX } else { 1 };
        (0..count).map(move |k| from_m + step_m * k as f64).take_while(move |&l| l <= to_m + 1e-9)
    }
}

/// One loop length's M-run NEES (one batch: run i uses `run_seed(seed, i)`). Serialized
/// camelCase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct NeesRun {
    /// The loop's straight length (m).
    pub loop_length_m: f64,
    /// M, the runs averaged.
    pub runs: usize,
    /// The batch's base seed.
    pub seed: u64,
    /// Time steps of every run.
    pub steps: usize,
    /// Fraction of steps whose M-run mean lies inside the band.
    pub inside_fraction: f64,
    /// Mean of the M-run mean over the last third of the steps.
    pub last_third_mean: f64,
    /// The M-run mean lies outside the band at every step of the last third
    /// ([`NeesStats::stays_out`]).
    pub leaves_and_stays_out: bool,
    /// The M-run mean NEES per step.
    pub mean_nees: Vec<f64>,
}

impl NeesRun {
    /// What a finished NEES lab gives.
    pub fn of(lab: &NeesLab) -> NeesRun {
        let c = lab.config();
        let stats: NeesStats = lab.stats();
        NeesRun {
            loop_length_m: c.world.straight_length_m,
            runs: c.runs,
            seed: c.seed,
            steps: lab.mean_nees().len(),
            inside_fraction: stats.inside_fraction,
            last_third_mean: stats.last_third_mean,
            leaves_and_stays_out: stats.stays_out,
            mean_nees: lab.mean_nees().to_vec(),
        }
    }
}

/// A NEES lab run to its end (its config says what it was run for): one batch.
#[derive(Debug, Clone)]
pub(crate) struct NeesCell {
    /// The lab.
    pub lab: NeesLab,
}

impl Cell for NeesCell {
    type Output = NeesRun;
    fn run(&mut self, budget: usize, _: &mut dyn FnMut() -> f64) -> usize {
        let before = self.lab.remaining_run_steps();
        self.lab.advance(budget);
        before - self.lab.remaining_run_steps()
    }
    fn remaining(&self) -> u64 {
        self.lab.remaining_run_steps() as u64
    }
    fn output(&self) -> NeesRun {
        NeesRun::of(&self.lab)
    }
}

/// The NEES lab of one batch: `runs` runs of `laps` laps on `world` with its straights
/// set to `loop_length_m`, base seed `seed`, 95 % bands, filters linearized as
/// `linearization`.
pub fn nees_batch_config(
    world: &WorldConfig,
    loop_length_m: f64,
    runs: usize,
    laps: f64,
    seed: u64,
    linearization: Linearization,
) -> NeesConfig {
    let world = WorldConfig { straight_length_m: loop_length_m, ..world.clone() };
    NeesConfig { world, runs, laps, seed, probability: 0.95, linearization }
}

/// [`nees_run_with`] for the standard EKF.
pub fn nees_run(
    world: &WorldConfig,
    loop_length_m: f64,
    runs: usize,
    laps: f64,
    seed: u64,
) -> Result<NeesRun, SlamError> {
    nees_run_with(world, loop_length_m, runs, laps, seed, Linearization::Standard)
}

/// One batch ([`nees_batch_config`]) run to its end.
///
/// # Errors
/// Returns the NEES lab's [`SlamError`] for an invalid world, run count or lap count.
pub fn nees_run_with(
    world: &WorldConfig,
    loop_length_m: f64,
    runs: usize,
    laps: f64,
    seed: u64,
    linearization: Linearization,
) -> Result<NeesRun, SlamError> {
    let list = NeesListPlan::new(vec![nees_batch_config(world, loop_length_m, runs, laps, seed, linearization)])?;
    let done = Stepper::new(list).run_to_end()?;
    done.runs.into_iter().next().ok_or(SlamError::InvalidConfig { field: "runs", reason: "nothing was run".into() })
}

/// A fixed list of NEES batches, run in order.
#[derive(Debug, Clone)]
pub(crate) struct NeesListPlan {
    configs: Vec<NeesConfig>,
    next: usize,
    /// One entry per batch finished, in the list's order.
    pub runs: Vec<NeesRun>,
}

impl NeesListPlan {
    /// The batches of `configs`, each validated here.
    pub fn new(configs: Vec<NeesConfig>) -> Result<Self, SlamError> {
        for c in &configs {
            c.validate()?;
        }
        Ok(NeesListPlan { configs, next: 0, runs: Vec::new() })
    }
}

impl Plan for NeesListPlan {
    type Cell = NeesCell;
    fn cells(&self) -> usize {
        self.configs.len()
    }
    fn cell(&self, index: usize) -> Result<NeesCell, SlamError> {
        Ok(NeesCell { lab: NeesLab::new(self.configs[index].clone())? })
    }
    fn cell_units(&self, index: usize) -> u64 {
        let c = &self.configs[index];
        (c.runs * c.steps_per_run()) as u64
    }
    fn next_index(&self) -> Option<usize> {
        (self.next < self.configs.len()).then_some(self.next)
    }
    fn take(&mut self, index: usize, run: NeesRun) {
        self.next = index + 1;
        self.runs.push(run);
    }
    fn remaining_units(&self) -> u64 {
        (self.next.min(self.configs.len())..self.configs.len()).map(|i| self.cell_units(i)).sum()
    }
    fn wanted(&self) -> Vec<usize> {
        slowest_first(self, self.next..self.configs.len())
    }
    fn fits(&self, index: usize, run: &NeesRun) -> bool {
        run_fits(&self.configs[index], run)
    }
}

/// Whether `run` can be what the batch of `config` gives: its loop, seed, runs and steps.
fn run_fits(config: &NeesConfig, run: &NeesRun) -> bool {
    run.loop_length_m.to_bits() == config.world.straight_length_m.to_bits()
        && run.seed == config.seed
        && run.runs == config.runs
        && run.steps == config.steps_per_run()
}

/// When a sweep stops before its last loop length.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
#[non_exhaustive]
pub enum SweepStop {
    /// Every batch at every loop length (what a reader plots).
    Never,
    /// Each batch stops at the first loop length at which it stays out (F4: all that is
    /// needed for each batch's shortest leaving loop); the sweep ends when every batch has.
    PerBatch,
    /// The sweep ends after the first loop length whose median last-third mean over the
    /// batches lies above the band (F7's exercise-8 sweep).
    MedianAbove,
}

/// A loop-length sweep's setup. `Default`: the figure table's F4 sweep — 2 … 30 m in 2 m
/// steps, 40 runs of 2 laps, 9 batches (base seeds 1 … 9), 95 % bands, the standard EKF —
/// run at every length (the impl lives beside F4's setup, `figures/f4_nees.rs`, which
/// this module's sweeps serve).
#[derive(Debug, Clone, PartialEq)]
pub struct LoopLengthSweepConfig {
    /// The world of every run; its `straight_length_m` is replaced by each swept length.
    pub world: WorldConfig,
    /// The loop lengths.
    pub sweep: LoopSweep,
    /// M, runs per batch.
    pub runs: usize,
    /// Laps each run drives.
    pub laps: f64,
    /// Batches per loop length, in 1..=[`MAX_SWEEP_BATCHES`].
    pub batches: usize,
    /// Batch b (from 0) uses base seed `first_seed + b`.
    pub first_seed: u64,
    /// Where every filter linearizes.
    pub linearization: Linearization,
    /// When the sweep stops early.
    pub stop: SweepStop,
}

impl LoopLengthSweepConfig {
    /// The NEES lab of batch `b` (from 0) at `loop_length_m`.
    fn batch(&self, loop_length_m: f64, b: usize) -> NeesConfig {
        nees_batch_config(
            &self.world,
            loop_length_m,
            self.runs,
            self.laps,
            self.first_seed + b as u64,
            self.linearization,
        )
    }

    /// Checks every field, building nothing.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] for a sweep without lengths or with more than
    /// [`MAX_SWEEP_LENGTHS`], `batches` outside 1..=[`MAX_SWEEP_BATCHES`], seeds that
    /// would pass `u64::MAX`, or a batch the NEES lab refuses (runs, laps, an invalid
    /// world or loop length).
    pub fn validate(&self) -> Result<(), SlamError> {
        let n = self.sweep.lengths().take(MAX_SWEEP_LENGTHS + 1).count();
        if n == 0 || n > MAX_SWEEP_LENGTHS {
            return Err(SlamError::InvalidConfig {
                field: "sweep",
                reason: format!(
                    "must hold 1..={MAX_SWEEP_LENGTHS} loop lengths, got {}{} from {} to {} m in {} m steps",
                    n.min(MAX_SWEEP_LENGTHS),
                    if n > MAX_SWEEP_LENGTHS { "+" } else { "" },
                    self.sweep.from_m,
                    self.sweep.to_m,
                    self.sweep.step_m
                ),
            });
        }
        if self.batches == 0 || self.batches > MAX_SWEEP_BATCHES {
            return Err(SlamError::InvalidConfig {
                field: "batches",
                reason: format!("must be in 1..={MAX_SWEEP_BATCHES}, got {}", self.batches),
            });
        }
        if self.first_seed.checked_add(self.batches as u64 - 1).is_none() {
            return Err(SlamError::InvalidConfig {
                field: "first_seed",
                reason: format!("{} + {} batches passes u64::MAX", self.first_seed, self.batches),
            });
        }
        for length in self.sweep.lengths() {
            self.batch(length, 0).validate()?;
        }
        Ok(())
    }
}

/// One loop length of a sweep: the batches run there. Serialized camelCase.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct LoopLengthPoint {
    /// The loop's straight length (m).
    pub loop_length_m: f64,
    /// Time steps of every run.
    pub steps: usize,
    /// The base seeds of the batches run here, in order (a [`SweepStop::PerBatch`] sweep
    /// skips the batches that already stayed out at a shorter loop).
    pub seeds: Vec<u64>,
    /// Per batch: the mean NEES's mean over the last third.
    pub last_third_mean: super::Spread,
    /// Per batch: the fraction of steps whose mean lies inside the band.
    pub inside_fraction: super::Spread,
    /// Batches whose mean stays out ([`NeesStats::stays_out`]).
    pub stays_out: usize,
    /// `stays_out` over the batches run here.
    pub stays_out_fraction: f64,
}

/// A loop-length sweep so far. Serialized camelCase; `shortestLeavingLoopM` and
/// `medianLeavingLoopM` absent until known.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct LoopLengthSweepResult {
    /// The 95 % band of the M-run mean NEES (3 dof).
    pub band: [f64; 2],
    /// M, runs per batch.
    pub runs: usize,
    /// Laps each run drives.
    pub laps: f64,
    /// Batches per loop length.
    pub batches: usize,
    /// Every loop length finished, in order.
    pub points: Vec<LoopLengthPoint>,
    /// Per batch (from `first_seed`): the shortest loop of the finished ones at which it
    /// stays out; `None` while it has not.
    #[cfg_attr(feature = "typescript", ts(type = "(number | undefined)[]"))]
    pub shortest_by_batch: Vec<Option<f64>>,
    /// Exercise 5's answer by the F4 rule: the median over batches of
    /// `shortest_by_batch`, a batch that never stayed out counting as longest. Known once
    /// the sweep is done (`None` if the median batch never stayed out).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", ts(optional))]
    pub shortest_leaving_loop_m: Option<f64>,
    /// The shortest finished loop whose median last-third mean over the batches lies
    /// above the band (the curve's reading).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", ts(optional))]
    pub median_leaving_loop_m: Option<f64>,
}

/// The median over batches of each batch's shortest leaving loop, a batch that never
/// left (NaN or `None`) counting as longest: infinite if most never left.
pub fn median_shortest(shortest: &[f64]) -> f64 {
    median_in_place(&mut shortest.iter().map(|v| if v.is_nan() { f64::INFINITY } else { *v }).collect::<Vec<_>>())
}

/// The cells of a loop-length sweep: length after length, batch after batch (cell
/// `l × batches + b` is batch b at the sweep's l-th length).
#[derive(Debug, Clone)]
pub(crate) struct LoopSweepPlan {
    config: LoopLengthSweepConfig,
    lengths: Vec<f64>,
    band: (f64, f64),
    /// The loop length under way, and the first batch there not taken yet.
    li: usize,
    bi: usize,
    /// The batches finished at the loop length under way.
    current: Vec<NeesRun>,
    shortest: Vec<Option<f64>>,
    points: Vec<LoopLengthPoint>,
    stopped: bool,
}

impl LoopSweepPlan {
    pub(crate) fn new(config: LoopLengthSweepConfig) -> Result<Self, SlamError> {
        config.validate()?;
        let lengths: Vec<f64> = config.sweep.lengths().collect();
        Ok(LoopSweepPlan {
            band: mean_chi2_band(config.runs, 3, 0.95),
            shortest: vec![None; config.batches],
            lengths,
            li: 0,
            bi: 0,
            current: Vec::new(),
            points: Vec::new(),
            stopped: false,
            config,
        })
    }

    /// Whether batch `b` still runs at the loop length under way.
    fn runs_batch(&self, b: usize) -> bool {
        self.config.stop != SweepStop::PerBatch || self.shortest[b].is_none()
    }

    /// The next batch from `from` on that runs at the loop length under way.
    fn next_batch(&self, from: usize) -> Option<usize> {
        (from..self.config.batches).find(|&b| self.runs_batch(b))
    }

    fn finish_length(&mut self) {
        let runs = core::mem::take(&mut self.current);
        let length = self.lengths[self.li];
        for r in &runs {
            let b = (r.seed - self.config.first_seed) as usize;
            if r.leaves_and_stays_out && self.shortest[b].is_none() {
                self.shortest[b] = Some(length);
            }
        }
        let stays_out = runs.iter().filter(|r| r.leaves_and_stays_out).count();
        let point = LoopLengthPoint {
            loop_length_m: length,
            steps: runs.first().map_or(0, |r| r.steps),
            seeds: runs.iter().map(|r| r.seed).collect(),
            last_third_mean: super::Spread::of(runs.iter().map(|r| r.last_third_mean).collect()),
            inside_fraction: super::Spread::of(runs.iter().map(|r| r.inside_fraction).collect()),
            stays_out,
            stays_out_fraction: stays_out as f64 / runs.len().max(1) as f64,
        };
        let above = point.last_third_mean.median > self.band.1;
        self.points.push(point);
        self.li += 1;
        self.bi = 0;
        self.stopped = match self.config.stop {
            SweepStop::Never => false,
            SweepStop::PerBatch => self.shortest.iter().all(Option::is_some),
            SweepStop::MedianAbove => above,
        } || self.li >= self.lengths.len();
    }

    pub(crate) fn result(&self) -> LoopLengthSweepResult {
        let median_leaving =
            self.points.iter().find(|p| p.last_third_mean.median > self.band.1).map(|p| p.loop_length_m);
        let shortest = median_shortest(&self.shortest.iter().map(|s| s.unwrap_or(f64::NAN)).collect::<Vec<_>>());
        LoopLengthSweepResult {
            band: [self.band.0, self.band.1],
            runs: self.config.runs,
            laps: self.config.laps,
            batches: self.config.batches,
            points: self.points.clone(),
            shortest_by_batch: self.shortest.clone(),
            shortest_leaving_loop_m: if self.stopped && shortest.is_finite() { Some(shortest) } else { None },
            median_leaving_loop_m: median_leaving,
        }
    }

    /// Per batch: the shortest leaving loop, NaN where none (F4's form).
    pub(crate) fn shortest_by_batch(&self) -> Vec<f64> {
        self.shortest.iter().map(|s| s.unwrap_or(f64::NAN)).collect()
    }

    /// The points finished.
    pub(crate) fn points(&self) -> &[LoopLengthPoint] {
        &self.points
    }
}

impl LoopSweepPlan {
    /// The work units of one batch at `length`.
    fn cost(&self, length: f64) -> u64 {
        let c = self.config.batch(length, 0);
        (c.runs * c.steps_per_run()) as u64
    }
}

impl Plan for LoopSweepPlan {
    type Cell = NeesCell;

    fn cells(&self) -> usize {
        self.lengths.len() * self.config.batches
    }

    fn cell(&self, index: usize) -> Result<NeesCell, SlamError> {
        let b = self.config.batches;
        Ok(NeesCell { lab: NeesLab::new(self.config.batch(self.lengths[index / b], index % b))? })
    }

    fn cell_units(&self, index: usize) -> u64 {
        self.cost(self.lengths[index / self.config.batches])
    }

    fn next_index(&self) -> Option<usize> {
        if self.stopped {
            return None;
        }
        // A length holds a batch to run whenever the sweep goes on (a PerBatch sweep
        // stops once every batch has stayed out).
        self.next_batch(self.bi).map(|b| self.li * self.config.batches + b)
    }

    fn take(&mut self, index: usize, run: NeesRun) {
        self.bi = index % self.config.batches + 1;
        self.current.push(run);
        if self.next_batch(self.bi).is_none() {
            self.finish_length();
        }
    }

    fn remaining_units(&self) -> u64 {
        if self.stopped {
            return 0;
        }
        let here = (self.bi..self.config.batches).filter(|&b| self.runs_batch(b)).count() as u64
            * self.cost(self.lengths[self.li]);
        let later = self.lengths[self.li + 1..].iter().map(|&l| self.cost(l));
        let active = (0..self.config.batches).filter(|&b| self.runs_batch(b)).count() as u64;
        match self.config.stop {
            // One length ahead: whether the sweep goes on is decided as it goes.
            SweepStop::MedianAbove => here + later.take(1).sum::<u64>() * self.config.batches as u64,
            _ => here + later.sum::<u64>() * active,
        }
    }

    fn wanted(&self) -> Vec<usize> {
        if self.stopped {
            return Vec::new();
        }
        let nb = self.config.batches;
        let here = (self.bi..nb).filter(|&b| self.runs_batch(b)).map(|b| self.li * nb + b);
        // Batches that stayed out are not run again; which batches do at a later length,
        // and whether the sweep gets there, is decided as it goes: with a stop, only the
        // next length is wanted after this one (a pool runs it only on a worker that would
        // wait otherwise), never cells further ahead.
        let ahead = match self.config.stop {
            SweepStop::Never => self.lengths.len(),
            _ => (self.li + 2).min(self.lengths.len()),
        };
        let later = (self.li + 1..ahead).flat_map(|l| (0..nb).filter(|&b| self.runs_batch(b)).map(move |b| l * nb + b));
        match self.config.stop {
            SweepStop::Never => slowest_first(self, here.chain(later)),
            _ => {
                let mut v = slowest_first(self, here);
                v.extend(later);
                v
            }
        }
    }

    fn needed(&self) -> Vec<usize> {
        // Without a stop, every batch at every length; with one, the length under way:
        // which batches run at the next one, and whether the sweep gets there, this one
        // decides.
        if self.config.stop == SweepStop::Never {
            return self.wanted();
        }
        if self.stopped {
            return Vec::new();
        }
        let nb = self.config.batches;
        slowest_first(self, (self.bi..nb).filter(|&b| self.runs_batch(b)).map(|b| self.li * nb + b))
    }

    fn fits(&self, index: usize, run: &NeesRun) -> bool {
        let b = self.config.batches;
        run_fits(&self.config.batch(self.lengths[index / b], index % b), run)
    }
}

chunked_runner! {
    /// Exercise 5's loop-length sweep, in chunks (see the module docs).
    pub struct LoopLengthSweep(Stepper<LoopSweepPlan>);
    config: LoopLengthSweepConfig, result: LoopLengthSweepResult;
    share: LoopLengthSweepShare, merge: LoopLengthSweepMerge, partial: LoopLengthSweepPartial = NeesRun, name: "loopLengthSweep";
    advance: "Does at most `budget` run-steps (one step of one of a NEES lab's runs).";
    progress: "Run-steps done over the estimate of all of them, never decreasing.";
    result: "The finished loop lengths and what they give.";
}
