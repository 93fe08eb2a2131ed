//! Exercises 6 and 7 over many seeds: the poisoned web run once per seed at every point
//! of a sweep, its counts summarized per point ([`Spread`]: mean, quartiles, extremes,
//! every seed's value).
//!
//! - [`GateSweep`] (exercise 6): duplicates and wrong associations after three laps
//!   without clutter, against γ_gate. Too small a gate rejects a landmark's own
//!   re-sightings and re-maps it (duplicates, the left arm of the U: more landmarks than
//!   beacons); too large a gate lets close beacons swallow each other's detections (wrong
//!   associations, the right arm), and its duplicates are swaps: a beacon never mapped
//!   beside its neighbour mapped twice (the unmapped beacons).
//! - [`ClutterSweep`] (exercise 7): false landmarks after 500 frames against the clutter
//!   rate, with and without the provisional list, and the rate at which the list stops
//!   helping by the rule of [`LIST_HELPS_FACTOR`].
//!
//! Both take a *base* [`PoisonedConfig`]: every field of it reaches every run except the
//! ones the sweep sets (the seed, and the gate or the clutter rate and the list), so a
//! field added to the poisoned web flows through. The counts are the poisoned web's own
//! (see its module docs for "duplicate", "false landmark" and "wrong association").

use serde::Serialize;

use crate::filter::JcbbStats;
use crate::labs::chunked::{chunked_runner, slowest_first, Plan, WebCell, WebRun};
use crate::labs::{PoisonedConfig, PoisonedWeb, Spread};
use crate::sim::WorldConfig;
use crate::SlamError;

/// The gates (χ²(2) values) exercise 6's sweep runs by default: the chapter's 3, 5.99
/// (95 %), 9.21 (99 %) and 20, and enough between them for a curve.
pub const GATE_SWEEP_GATES: [f64; 11] = [3.0, 4.0, 5.0, 5.99, 7.0, 8.0, 9.21, 11.0, 13.0, 16.0, 20.0];

/// The clutter rates (false detections per frame) exercise 7's sweep runs by default:
/// from none to past the rate at which the provisional list stops helping (the sweep
/// stops there by default: the runs at high clutter are the costly ones).
pub const CLUTTER_SWEEP_RATES: [f64; 14] = [0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0];

/// The provisional list *helps* at a clutter rate while the filter without it keeps at
/// least this many times as many false landmarks as the filter with it; it stops helping
/// at the first swept rate above 0 where the mean without the list falls below
/// `LIST_HELPS_FACTOR ×` the mean with it — from there on the list no longer halves the
/// false landmarks. (On the apartment the factor falls steadily as the rate grows; past
/// that rate the two curves run almost parallel, each extra clutter detection per frame
/// adding nearly as many false landmarks with the list as without: clutter falls in a
/// candidate's gate often enough to be confirmed by chance.)
pub const LIST_HELPS_FACTOR: f64 = 2.0;

/// Most seeds an association sweep runs per point.
pub const MAX_ASSOCIATION_SEEDS: usize = 1000;
/// Most points an association sweep holds.
pub const MAX_ASSOCIATION_POINTS: usize = 200;

fn check_sweep(field: &'static str, points: &[f64], seeds: usize, first_seed: u64) -> Result<(), SlamError> {
    if points.is_empty() || points.len() > MAX_ASSOCIATION_POINTS {
        return Err(SlamError::InvalidConfig {
            field,
            reason: format!("must hold 1..={MAX_ASSOCIATION_POINTS} values, got {}", points.len()),
        });
    }
    if seeds == 0 || seeds > MAX_ASSOCIATION_SEEDS {
        return Err(SlamError::InvalidConfig {
            field: "seeds",
            reason: format!("must be in 1..={MAX_ASSOCIATION_SEEDS}, got {seeds}"),
        });
    }
    if first_seed.checked_add(seeds as u64 - 1).is_none() {
        return Err(SlamError::InvalidConfig {
            field: "first_seed",
            reason: format!("{first_seed} + {seeds} seeds passes u64::MAX"),
        });
    }
    Ok(())
}

fn counts(runs: &[WebRun], f: fn(&WebRun) -> usize) -> Spread {
    Spread::of(runs.iter().map(|s| f(s) as f64).collect())
}

// ------------------------------------------------------------------ gate sweep

/// Exercise 6's sweep. `Default`: the chapter's web without clutter
/// ([`GateSweepConfig::exercise_base`]), [`GATE_SWEEP_GATES`], seeds 1..=20, three laps.
#[derive(Debug, Clone, PartialEq)]
pub struct GateSweepConfig {
    /// Every run's config but its seed and gate.
    pub base: PoisonedConfig,
    /// The gates (χ²(2) values), in the order they are run and reported.
    pub gates: Vec<f64>,
    /// Seeds per gate, `first_seed, first_seed + 1, …`.
    pub seeds: usize,
    /// The first seed.
    pub first_seed: u64,
    /// Laps each run drives (the counts are read after the last frame).
    pub laps: usize,
}

impl GateSweepConfig {
    /// Exercise 6's base: the chapter's poisoned web with the clutter rate set to zero.
    pub fn exercise_base() -> PoisonedConfig {
        let d = PoisonedConfig::default();
        PoisonedConfig { world: WorldConfig { clutter_rate: 0.0, ..d.world.clone() }, ..d }
    }

    /// Checks every field (and every gate against the base), building no run.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] for no gates (or more than [`MAX_ASSOCIATION_POINTS`]),
    /// `seeds` outside 1..=[`MAX_ASSOCIATION_SEEDS`], seeds past `u64::MAX`, `laps` of 0
    /// or above 1000, or a gate or base the poisoned web refuses.
    pub fn validate(&self) -> Result<(), SlamError> {
        check_sweep("gates", &self.gates, self.seeds, self.first_seed)?;
        if self.laps == 0 || self.laps > 1000 {
            return Err(SlamError::InvalidConfig {
                field: "laps",
                reason: format!("must be in 1..=1000, got {}", self.laps),
            });
        }
        for &gate in &self.gates {
            PoisonedConfig { gate, ..self.base.clone() }.validate()?;
        }
        Ok(())
    }
}

impl Default for GateSweepConfig {
    fn default() -> Self {
        GateSweepConfig {
            base: GateSweepConfig::exercise_base(),
            gates: GATE_SWEEP_GATES.to_vec(),
            seeds: 20,
            first_seed: 1,
            laps: 3,
        }
    }
}

/// One gate over every seed. Serialized camelCase.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct GatePoint {
    /// γ_gate (χ²(2) value).
    pub gate: f64,
    /// Live duplicates after the laps.
    pub duplicates: Spread,
    /// Wrong associations during the laps.
    pub wrong: Spread,
    /// Live false landmarks after the laps.
    pub false_landmarks: Spread,
    /// Beacons detected but unmapped after the laps: beside the duplicates, a swap's mark
    /// (see the poisoned web's module docs).
    pub unmapped_beacons: Spread,
    /// Live landmarks after the laps.
    pub landmarks: Spread,
}

/// A gate sweep so far. Serialized camelCase.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct GateSweepResult {
    /// Seeds per gate.
    pub seeds: usize,
    /// The beacons of the swept world.
    pub beacons: usize,
    /// Laps each run drives.
    pub laps: usize,
    /// Frames each run drives.
    pub steps: usize,
    /// Every gate finished, in the config's order.
    pub points: Vec<GatePoint>,
}

/// The cells of a gate sweep: gate after gate, seed after seed (cell `g × seeds + s` is
/// seed `first_seed + s` at the g-th gate).
#[derive(Debug, Clone)]
pub(crate) struct GateSweepPlan {
    config: GateSweepConfig,
    frames: usize,
    /// The gate under way, and the cells taken there.
    gi: usize,
    si: usize,
    current: Vec<WebRun>,
    points: Vec<GatePoint>,
    /// JCBB's search work over every finished run (zero under individual association).
    search: JcbbStats,
}

impl GateSweepPlan {
    pub(crate) fn new(config: GateSweepConfig) -> Result<Self, SlamError> {
        config.validate()?;
        let frames = config.laps * config.base.world.steps_per_lap();
        Ok(GateSweepPlan {
            config,
            frames,
            gi: 0,
            si: 0,
            current: Vec::new(),
            points: Vec::new(),
            search: JcbbStats::default(),
        })
    }

    /// JCBB's search work summed over every finished run.
    pub(crate) fn search(&self) -> JcbbStats {
        self.search
    }

    /// The beacons of the swept world.
    pub(crate) fn beacons(&self) -> usize {
        self.config.base.world.beacons.len()
    }

    pub(crate) fn result(&self) -> GateSweepResult {
        GateSweepResult {
            seeds: self.config.seeds,
            beacons: self.beacons(),
            laps: self.config.laps,
            steps: self.frames,
            points: self.points.clone(),
        }
    }
}

impl Plan for GateSweepPlan {
    type Cell = WebCell;

    fn cells(&self) -> usize {
        self.config.gates.len() * self.config.seeds
    }

    fn cell(&self, index: usize) -> Result<WebCell, SlamError> {
        let seed = self.config.first_seed + (index % self.config.seeds) as u64;
        let gate = self.config.gates[index / self.config.seeds];
        let web = PoisonedWeb::new(PoisonedConfig { seed, gate, ..self.config.base.clone() })?;
        Ok(WebCell::new(web, self.frames))
    }

    fn cell_units(&self, _: usize) -> u64 {
        self.frames as u64
    }

    fn next_index(&self) -> Option<usize> {
        (self.gi < self.config.gates.len()).then_some(self.gi * self.config.seeds + self.si)
    }

    fn take(&mut self, index: usize, run: WebRun) {
        self.search.merge(&run.search);
        self.current.push(run);
        self.si = index % self.config.seeds + 1;
        if self.si == self.config.seeds {
            let runs = core::mem::take(&mut self.current);
            self.points.push(GatePoint {
                gate: self.config.gates[self.gi],
                duplicates: counts(&runs, |s| s.duplicates),
                wrong: counts(&runs, |s| s.wrong_associations),
                false_landmarks: counts(&runs, |s| s.false_landmarks),
                unmapped_beacons: counts(&runs, |s| s.unmapped_beacons),
                landmarks: counts(&runs, |s| s.landmarks),
            });
            self.gi += 1;
            self.si = 0;
        }
    }

    fn remaining_units(&self) -> u64 {
        let cells = (self.config.gates.len() - self.gi) * self.config.seeds - self.si;
        (cells * self.frames) as u64
    }

    fn wanted(&self) -> Vec<usize> {
        match self.next_index() {
            Some(next) => slowest_first(self, next..self.cells()),
            None => Vec::new(),
        }
    }
}

chunked_runner! {
    /// Exercise 6's gate sweep, in chunks (see the module docs).
    pub struct GateSweep(Stepper<GateSweepPlan>);
    config: GateSweepConfig, result: GateSweepResult;
    share: GateSweepShare, merge: GateSweepMerge, partial: GateSweepPartial = WebRun, name: "gateSweep";
    advance: "Does about `budget` work units: a frame weighs `1 + (3 + 2N)² / 4096` for a map of N landmarks.";
    progress: "Work units done over the estimate of all of them (which grows with the maps), never decreasing.";
    result: "The gates finished so far.";
}

// ------------------------------------------------------------------ clutter sweep

/// Exercise 7's sweep. `Default`: the chapter's web, [`CLUTTER_SWEEP_RATES`], seeds
/// 1..=10, 500 frames, stopping after the rate at which the list stops helping.
#[derive(Debug, Clone, PartialEq)]
pub struct ClutterSweepConfig {
    /// Every run's config but its seed, clutter rate and provisional list.
    pub base: PoisonedConfig,
    /// The clutter rates (false detections per frame), in the order run and reported.
    pub rates: Vec<f64>,
    /// Seeds per rate and list setting, `first_seed, first_seed + 1, …`.
    pub seeds: usize,
    /// The first seed.
    pub first_seed: u64,
    /// Frames each run drives.
    pub steps: usize,
    /// End the sweep after the first rate at which the list stops helping
    /// ([`list_stops_helping_at`]); the rates beyond it are not run.
    pub stop_when_list_stops_helping: bool,
}

impl Default for ClutterSweepConfig {
    fn default() -> Self {
        ClutterSweepConfig {
            base: PoisonedConfig::default(),
            rates: CLUTTER_SWEEP_RATES.to_vec(),
            seeds: 10,
            first_seed: 1,
            steps: 500,
            stop_when_list_stops_helping: true,
        }
    }
}

impl ClutterSweepConfig {
    fn run_config(&self, rate: f64, seed: u64, provisional: bool) -> PoisonedConfig {
        PoisonedConfig {
            world: WorldConfig { clutter_rate: rate, ..self.base.world.clone() },
            seed,
            provisional,
            ..self.base.clone()
        }
    }

    /// Checks every field (and every rate against the base), building no run.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] for no rates (or more than
    /// [`MAX_ASSOCIATION_POINTS`]), `seeds` outside 1..=[`MAX_ASSOCIATION_SEEDS`], seeds
    /// past `u64::MAX`, `steps` of 0 or above 100 000, or a rate or base the poisoned web
    /// refuses.
    pub fn validate(&self) -> Result<(), SlamError> {
        check_sweep("rates", &self.rates, self.seeds, self.first_seed)?;
        if self.steps == 0 || self.steps > 100_000 {
            return Err(SlamError::InvalidConfig {
                field: "steps",
                reason: format!("must be in 1..=100000, got {}", self.steps),
            });
        }
        for &rate in &self.rates {
            self.run_config(rate, self.first_seed, true).validate()?;
        }
        Ok(())
    }
}

/// One clutter rate over every seed. Serialized camelCase.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct ClutterPoint {
    /// Expected false detections per frame.
    pub clutter_rate: f64,
    /// False landmarks after the run, with the provisional list.
    pub with: Spread,
    /// The same without the list.
    pub without: Spread,
    /// `without.mean / with.mean`: how many times fewer false landmarks the list leaves
    /// (infinite when the list leaves none and the filter without it some; NaN when
    /// neither does).
    pub reduction: f64,
}

/// A clutter sweep so far. Serialized camelCase; `listStopsHelpingAt` absent while no
/// finished rate meets the rule.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct ClutterSweepResult {
    /// Seeds per rate and list setting.
    pub seeds: usize,
    /// Frames each run drives.
    pub steps: usize,
    /// Every rate finished, in the config's order (up to the stop, if the sweep stops
    /// there).
    pub points: Vec<ClutterPoint>,
    /// The first finished rate above 0 at which the list stops helping
    /// ([`LIST_HELPS_FACTOR`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", ts(optional))]
    pub list_stops_helping_at: Option<f64>,
    /// At every finished rate above 0 the list leaves fewer false landmarks (on the mean
    /// over seeds) than no list.
    pub with_below_without: bool,
    /// [`LIST_HELPS_FACTOR`], the rule's factor.
    pub helps_factor: f64,
}

/// The first rate above 0 of `points` at which the list stops helping
/// ([`LIST_HELPS_FACTOR`]), if any.
pub fn list_stops_helping_at(points: &[ClutterPoint]) -> Option<f64> {
    points
        .iter()
        .find(|p| p.clutter_rate > 0.0 && p.without.mean < LIST_HELPS_FACTOR * p.with.mean)
        .map(|p| p.clutter_rate)
}

/// The cells of a clutter sweep: rate after rate, seed after seed, with the list then
/// without (cell `r × 2 seeds + 2s` is seed `first_seed + s` at the r-th rate with the
/// list, the next one the same without it).
#[derive(Debug, Clone)]
pub(crate) struct ClutterSweepPlan {
    config: ClutterSweepConfig,
    /// The rate under way, and the cells taken there.
    ri: usize,
    ci: usize,
    with: Vec<WebRun>,
    without: Vec<WebRun>,
    points: Vec<ClutterPoint>,
    /// Work units per frame of the last finished cell with the list and without it, and
    /// the rate it ran at: what the cells to come are estimated from
    /// ([`ClutterSweepPlan::units_per_frame_at`]).
    units_per_frame: [f64; 2],
    measured_at: [f64; 2],
    /// The same at the rate before that one (rate 0: none yet), for the growth's power.
    before: [(f64, f64); 2],
    /// JCBB's search work over every finished run (zero under individual association).
    search: JcbbStats,
}

impl ClutterSweepPlan {
    pub(crate) fn new(config: ClutterSweepConfig) -> Result<Self, SlamError> {
        config.validate()?;
        Ok(ClutterSweepPlan {
            config,
            ri: 0,
            ci: 0,
            with: Vec::new(),
            without: Vec::new(),
            points: Vec::new(),
            units_per_frame: [1.0, 1.0],
            measured_at: [0.0, 0.0],
            before: [(0.0, 1.0); 2],
            search: JcbbStats::default(),
        })
    }

    pub(crate) fn result(&self) -> ClutterSweepResult {
        ClutterSweepResult {
            seeds: self.config.seeds,
            steps: self.config.steps,
            list_stops_helping_at: list_stops_helping_at(&self.points),
            with_below_without: self
                .points
                .iter()
                .filter(|p| p.clutter_rate > 0.0)
                .all(|p| p.with.mean < p.without.mean),
            helps_factor: LIST_HELPS_FACTOR,
            points: self.points.clone(),
        }
    }

    /// The points finished.
    pub(crate) fn points(&self) -> &[ClutterPoint] {
        &self.points
    }

    /// JCBB's search work summed over every finished run.
    pub(crate) fn search(&self) -> JcbbStats {
        self.search
    }
}

impl Plan for ClutterSweepPlan {
    type Cell = WebCell;

    fn cells(&self) -> usize {
        self.config.rates.len() * 2 * self.config.seeds
    }

    fn cell(&self, index: usize) -> Result<WebCell, SlamError> {
        let per_rate = 2 * self.config.seeds;
        let (rate, ci) = (self.config.rates[index / per_rate], index % per_rate);
        let seed = self.config.first_seed + (ci / 2) as u64;
        let web = PoisonedWeb::new(self.config.run_config(rate, seed, ci % 2 == 0))?;
        Ok(WebCell::new(web, self.config.steps))
    }

    fn cell_units(&self, index: usize) -> u64 {
        let rate = self.config.rates[index / (2 * self.config.seeds)];
        (self.units_per_frame_at(index % 2, rate) * self.config.steps as f64) as u64
    }

    fn next_index(&self) -> Option<usize> {
        if self.stopped() || self.ri >= self.config.rates.len() {
            return None;
        }
        Some(self.ri * 2 * self.config.seeds + self.ci)
    }

    fn take(&mut self, index: usize, run: WebRun) {
        self.search.merge(&run.search);
        let setting = index % 2;
        let rate = self.config.rates[index / (2 * self.config.seeds)];
        if rate != self.measured_at[setting] {
            self.before[setting] = (self.measured_at[setting], self.units_per_frame[setting]);
        }
        self.units_per_frame[setting] = (run.units as f64 / self.config.steps as f64).max(1.0);
        self.measured_at[setting] = rate;
        if setting == 0 {
            self.with.push(run);
        } else {
            self.without.push(run);
        }
        self.ci = index % (2 * self.config.seeds) + 1;
        if self.ci == 2 * self.config.seeds {
            let with = counts(&core::mem::take(&mut self.with), |s| s.false_landmarks);
            let without = counts(&core::mem::take(&mut self.without), |s| s.false_landmarks);
            self.points.push(ClutterPoint {
                clutter_rate: self.config.rates[self.ri],
                reduction: without.mean / with.mean,
                with,
                without,
            });
            self.ri += 1;
            self.ci = 0;
        }
    }

    fn remaining_units(&self) -> u64 {
        if self.stopped() {
            return 0;
        }
        let first = self.ri * 2 * self.config.seeds + self.ci;
        (first..self.cells()).map(|i| self.cell_units(i)).sum()
    }

    fn wanted(&self) -> Vec<usize> {
        let Some(next) = self.next_index() else { return Vec::new() };
        // Rate by rate: whether the sweep reaches the next rate is decided at this one, so
        // the next rate's cells are wanted after this one's, and none further ahead (a
        // pool runs them only on a worker that would wait otherwise).
        let per_rate = 2 * self.config.seeds;
        let mut v = slowest_first(self, next..(self.ri + 1) * per_rate);
        let after = (self.ri + 1).min(self.config.rates.len());
        v.extend(slowest_first(self, after * per_rate..((after + 1) * per_rate).min(self.cells())));
        v
    }
    fn needed(&self) -> Vec<usize> {
        // The rate under way; a later rate only if the sweep does not stop at this one.
        let Some(next) = self.next_index() else { return Vec::new() };
        slowest_first(self, next..(self.ri + 1) * 2 * self.config.seeds)
    }
}

impl ClutterSweepPlan {
    /// The work units per frame expected of a run with the list (`setting` 0) or without
    /// it (1) at clutter `rate`, from the last finished runs of that setting: 1 + (3 +
    /// 2N)² / 4096 whose second term grows as a power of the rate, since the false
    /// landmarks N of a frame grow with it. The power is the one between the last two
    /// rates measured, held to [0, 1] (the estimate counts every rate to the end of the
    /// list, past where the sweep may stop, so it leans low per rate), and 1 until two
    /// are. Only the progress and the hand-out order read it; at a rate already measured
    /// it is that run's.
    fn units_per_frame_at(&self, setting: usize, rate: f64) -> f64 {
        let (u, at) = (self.units_per_frame[setting], self.measured_at[setting]);
        if at <= 0.0 || rate <= at {
            return u;
        }
        let (r0, u0) = self.before[setting];
        let power = if r0 > 0.0 && u0 > 1.0 && u > 1.0 && at > r0 {
            ((u - 1.0) / (u0 - 1.0)).ln() / (at / r0).ln()
        } else {
            1.0
        };
        1.0 + (u - 1.0) * (rate / at).powf(power.clamp(0.0, 1.0))
    }

    fn stopped(&self) -> bool {
        self.config.stop_when_list_stops_helping && list_stops_helping_at(&self.points).is_some()
    }
}

chunked_runner! {
    /// Exercise 7's clutter sweep, in chunks (see the module docs).
    pub struct ClutterSweep(Stepper<ClutterSweepPlan>);
    config: ClutterSweepConfig, result: ClutterSweepResult;
    share: ClutterSweepShare, merge: ClutterSweepMerge, partial: ClutterSweepPartial = WebRun, name: "clutterSweep";
    advance: "Does about `budget` work units: a frame weighs `1 + (3 + 2N)² / 4096` for a map of N landmarks, so a budget buys about as much time at high clutter as at low.";
    progress: "Work units done over the estimate of all of them (which grows with the maps), never decreasing.";
    result: "The rates finished so far.";
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::labs::chunked::Cell;

    /// Runs cell `index` of `plan` to its end and hands its output to the plan.
    fn run_and_take(plan: &mut ClutterSweepPlan, index: usize) -> u64 {
        let mut cell = plan.cell(index).unwrap();
        while cell.remaining() > 0 {
            cell.run(1 << 20, &mut || 0.0);
        }
        let run = cell.output();
        let units = run.units;
        plan.take(index, run);
        units
    }

    #[test]
    fn a_rate_is_estimated_from_the_two_rates_before_it() {
        let config = ClutterSweepConfig {
            rates: vec![1.0, 2.0, 6.0],
            seeds: 1,
            steps: 300,
            stop_when_list_stops_helping: false,
            ..ClutterSweepConfig::default()
        };
        let mut plan = ClutterSweepPlan::new(config).unwrap();
        for i in 0..4 {
            run_and_take(&mut plan, i);
        }
        // Without the list (cell 5) at three times the rate: the estimate against what the
        // run takes, and against the estimate that ignores the rate (the last run's units).
        let estimate = plan.cell_units(5) as f64;
        let blind = plan.units_per_frame[1] * 300.0;
        assert_eq!(plan.remaining_units(), plan.cell_units(4) + plan.cell_units(5));
        run_and_take(&mut plan, 4);
        let took = run_and_take(&mut plan, 5) as f64;
        assert!(blind < 0.5 * took, "the rate-blind estimate {blind} against {took}");
        assert!((0.5..=2.0).contains(&(estimate / took)), "the estimate {estimate} against {took}");
        assert_eq!(plan.remaining_units(), 0);
    }
}
