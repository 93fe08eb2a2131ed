//! F4, consistency (D6): the M-run mean NEES of short loops stays inside the χ² band,
//! that of long loops leaves it and stays out; exercise 5 asks for the shortest loop
//! that does.

use serde::Serialize;

use super::table::{fixed, num, Measured, Row, Target};
use crate::filter::consistency::mean_chi2_band;
use crate::filter::Linearization;
use crate::labs::chunked::{Chain, Stepper};
use crate::labs::loop_sweep::{
    median_shortest, nees_batch_config, LoopLengthSweep, LoopLengthSweepConfig, LoopSweepPlan, NeesListPlan, SweepStop,
};
use crate::sim::WorldConfig;
use crate::stats::median;
use crate::SlamError;

pub use crate::labs::loop_sweep::{nees_run, nees_run_with, LoopSweep, NeesRun};

/// [`shortest_leaving_loop_with`] for the standard EKF (exercise 5).
pub fn shortest_leaving_loop(
    world: &WorldConfig,
    runs: usize,
    laps: f64,
    seed: u64,
    sweep: LoopSweep,
) -> Result<Option<f64>, SlamError> {
    shortest_leaving_loop_with(world, runs, laps, seed, sweep, Linearization::Standard)
}

/// The shortest loop length of `sweep` whose M-run mean NEES (one batch, base seed
/// `seed`, filters linearized as `linearization`) leaves the band and stays out; `None`
/// if none of the sweep does. A one-batch [`LoopLengthSweep`] stopped per batch. Returns
/// its [`SlamError`] for an empty sweep or a batch the NEES lab refuses.
pub fn shortest_leaving_loop_with(
    world: &WorldConfig,
    runs: usize,
    laps: f64,
    seed: u64,
    sweep: LoopSweep,
    linearization: Linearization,
) -> Result<Option<f64>, SlamError> {
    let config = LoopLengthSweepConfig {
        world: world.clone(),
        sweep,
        runs,
        laps,
        batches: 1,
        first_seed: seed,
        linearization,
        stop: SweepStop::PerBatch,
    };
    Ok(LoopLengthSweep::run(config)?.shortest_by_batch[0])
}

/// What F4 needs to know.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct F4Setup {
    /// M, runs per batch (the chapter's 40).
    pub runs: usize,
    /// Laps per run.
    pub laps: f64,
    /// Independent batches of M runs; batch b uses base seed b. One batch's curve is
    /// one draw of the widget's chart: its level is set by M persistent errors, so the
    /// figures report the median over batches, and every batch's value alongside.
    pub batches: usize,
    /// The loop that should stay inside the band (m).
    pub short_loop_m: f64,
    /// The loop that should leave it (m).
    pub long_loop_m: f64,
    /// Exercise 5's sweep.
    pub sweep: LoopSweep,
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
            sweep: LoopSweep { from_m: 2.0, to_m: 30.0, step_m: 2.0 },
            sweep_batches: 9,
        }
    }
}

/// Exercise 5's sweep as F4 runs it: F4's lengths, runs, laps and sweep batches, base seeds
/// from 1, the standard EKF, every length. Here rather than in `loop_sweep.rs`, which F4
/// builds on.
impl Default for LoopLengthSweepConfig {
    fn default() -> Self {
        let f4 = F4Setup::default();
        LoopLengthSweepConfig {
            world: WorldConfig::default(),
            sweep: f4.sweep,
            runs: f4.runs,
            laps: f4.laps,
            batches: f4.sweep_batches,
            first_seed: 1,
            linearization: Linearization::Standard,
            stop: SweepStop::Never,
        }
    }
}

/// F4: the band, a short and a long loop, and exercise 5's shortest leaving loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct F4 {
    /// What was run.
    pub setup: F4Setup,
    /// The 95 % band of the M-run mean NEES (3 dof).
    pub band: (f64, f64),
    /// The 95 % band of a single run's NEES.
    pub single_band: (f64, f64),
    /// Per batch: the short loop's fraction of steps inside the band.
    pub short_inside_by_batch: Vec<f64>,
    /// Per batch: the long loop's last-third mean NEES.
    pub long_last_third_by_batch: Vec<f64>,
    /// Per sweep batch: the shortest leaving loop (m); NaN where no loop of the sweep
    /// left the band.
    pub shortest_by_batch: Vec<f64>,
    /// Median over batches of `short_inside_by_batch`.
    pub short_loop_inside_fraction: f64,
    /// Median over batches of `long_last_third_by_batch`.
    pub long_loop_last_third_mean: f64,
    /// Median over sweep batches of `shortest_by_batch`, a batch that never left
    /// counting as longest (m; infinite if most never left).
    pub shortest_leaving_loop_m: f64,
}

impl F4 {
    /// F4's rows of the figure table.
    pub fn rows(&self) -> Vec<Row> {
        let s = &self.setup;
        vec![
            Row::new(
                "F4",
                &format!("{}-run 95% NEES band", s.runs),
                "[2.29, 3.81]",
                format!("[{:.3}, {:.3}]", self.band.0, self.band.1),
                Measured::Values(vec![self.band.0, self.band.1]),
                Target::Near { expected: vec![fixed(2.289, 3), fixed(3.805, 3)], tolerance: num(1e-3) },
            )
            .named("χ² quantiles"),
            Row::new(
                "F4",
                &format!("{} m loop: fraction of steps inside the band", s.short_loop_m),
                "inside",
                format!("{:.3}", self.short_loop_inside_fraction),
                Measured::Value(self.short_loop_inside_fraction),
                Target::AtLeast(fixed(0.95, 2)),
            ),
            Row::new(
                "F4",
                &format!("{} m loop: mean NEES over the last third", s.long_loop_m),
                "outside",
                format!("{:.2}", self.long_loop_last_third_mean),
                Measured::Value(self.long_loop_last_third_mean),
                Target::Above(fixed(self.band.1, 3)),
            ),
            Row::new(
                "F4",
                "shortest loop that leaves the band and stays out (m)",
                "exercise 5",
                format!("{}", self.shortest_leaving_loop_m),
                Measured::Value(self.shortest_leaving_loop_m),
                Target::Between(num(s.short_loop_m), num(s.long_loop_m)),
            ),
        ]
    }
}

/// F4's cells: per batch the short and the long loop, then exercise 5's sweep (each
/// batch stopped at its first leaving loop).
pub(crate) type F4Plan = Chain<NeesListPlan, LoopSweepPlan>;

/// F4's plan on `world`.
///
/// # Errors
/// Returns the NEES lab's [`SlamError`] for a setup it refuses.
pub(crate) fn f4_plan(world: &WorldConfig, setup: F4Setup) -> Result<F4Plan, SlamError> {
    let mut fixed = Vec::new();
    for b in 1..=setup.batches as u64 {
        for length in [setup.short_loop_m, setup.long_loop_m] {
            fixed.push(nees_batch_config(world, length, setup.runs, setup.laps, b, Linearization::Standard));
        }
    }
    let sweep = LoopLengthSweepConfig {
        world: world.clone(),
        sweep: setup.sweep,
        runs: setup.runs,
        laps: setup.laps,
        batches: setup.sweep_batches,
        first_seed: 1,
        linearization: Linearization::Standard,
        stop: SweepStop::PerBatch,
    };
    Ok(Chain::new(NeesListPlan::new(fixed)?, LoopSweepPlan::new(sweep)?))
}

impl F4 {
    /// F4 from its finished plan.
    pub(crate) fn from_plan(setup: F4Setup, plan: &F4Plan) -> F4 {
        let runs = &plan.first.runs;
        let short: Vec<f64> = runs.iter().step_by(2).map(|r| r.inside_fraction).collect();
        let long: Vec<f64> = runs.iter().skip(1).step_by(2).map(|r| r.last_third_mean).collect();
        let shortest = plan.second.shortest_by_batch();
        F4 {
            setup,
            band: mean_chi2_band(setup.runs, 3, 0.95),
            single_band: mean_chi2_band(1, 3, 0.95),
            short_loop_inside_fraction: median(&short),
            long_loop_last_third_mean: median(&long),
            shortest_leaving_loop_m: median_shortest(&shortest),
            short_inside_by_batch: short,
            long_last_third_by_batch: long,
            shortest_by_batch: shortest,
        }
    }
}

/// F4 on `world`.
///
/// # Errors
/// Returns the NEES lab's [`SlamError`] for a setup it refuses.
pub fn f4(world: &WorldConfig, setup: F4Setup) -> Result<F4, SlamError> {
    let plan = Stepper::new(f4_plan(world, setup)?).run_to_end()?;
    Ok(F4::from_plan(setup, &plan))
}
