//! F7, the chapter's first exit measured: on the loop where F4's standard filter
//! leaves the band, first-estimates Jacobians and the right-invariant EKF keep it far
//! closer; exercise 8 finds the loop at which even the invariant filter leaves.

use serde::Serialize;

use super::f4_nees::{F4Setup, LoopSweep};
use super::table::{decimals_against, fixed, num, Measured, Row, Target};
use crate::filter::consistency::mean_chi2_band;
use crate::filter::Linearization;
use crate::labs::chunked::{Chain, Stepper};
use crate::labs::loop_sweep::{nees_batch_config, LoopLengthSweepConfig, LoopSweepPlan, NeesListPlan, SweepStop};
use crate::sim::WorldConfig;
use crate::stats::median;
use crate::SlamError;

/// F7's bar for the right-invariant filter: its mean NEES inside the band on at least this
/// fraction of the steps (the chapter: it "helps a great deal").
pub const INVARIANT_INSIDE_AT_LEAST: f64 = 0.90;

/// The three linearizations F7 compares, in the order they are reported.
pub const F7_VARIANTS: [Linearization; 3] =
    [Linearization::Standard, Linearization::FirstEstimates, Linearization::RightInvariant];

/// One variant's M-run NEES on F7's loop, as medians over batches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct F7Variant {
    /// The filters' linearization (its serde form: `"standard"`, `"firstEstimates"`,
    /// `"rightInvariant"`).
    pub linearization: Linearization,
    /// Median over batches of the last-third mean NEES.
    pub last_third_mean_nees: f64,
    /// Median over batches of the fraction of steps inside the band.
    pub inside_fraction: f64,
    /// Per batch: the last-third mean NEES.
    pub last_third_by_batch: Vec<f64>,
    /// Per batch: the fraction of steps inside the band.
    pub inside_by_batch: Vec<f64>,
}

impl F7Variant {
    /// How far the last-third mean sits above E\[ε\] = 3.
    pub fn excess(&self) -> f64 {
        self.last_third_mean_nees - 3.0
    }
}

/// One loop of exercise 8's sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SweepPoint {
    /// The loop's straight length (m).
    pub loop_length_m: f64,
    /// Median over the sweep's batches of the invariant filter's last-third mean NEES.
    pub last_third_mean_nees: f64,
}

/// The standard, first-estimates and right-invariant filters on the same worlds (batch
/// b of every variant uses the same seeds, so the three see identical trajectories and
/// noise).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct F7 {
    /// The loop every variant drives: the shortest loop at which the standard filter's
    /// mean NEES leaves the band and stays out (F4's exercise 5).
    pub loop_length_m: f64,
    /// Batches per variant.
    pub batches: usize,
    /// Batches of exercise 8's sweep.
    pub sweep_batches: usize,
    /// The 95 % band of the M-run mean NEES.
    pub band: (f64, f64),
    /// One entry per linearization of [`F7_VARIANTS`], in order.
    pub variants: Vec<F7Variant>,
    /// Exercise 8: the shortest loop of the sweep at which the invariant filter's
    /// last-third mean NEES (median over the sweep's batches) also leaves the band;
    /// infinite if no loop of the sweep did.
    pub invariant_leaving_loop_m: f64,
    /// The sweep as run, up to and including the leaving loop.
    pub invariant_sweep_nees: Vec<SweepPoint>,
    /// Exercise 8's sweep.
    pub invariant_sweep: LoopSweep,
}

impl F7 {
    /// The variant linearized as `l`, if F7 ran it.
    pub fn variant(&self, l: Linearization) -> Option<&F7Variant> {
        self.variants.iter().find(|v| v.linearization == l)
    }

    /// F7's rows of the figure table (none if a variant is missing).
    pub fn rows(&self) -> Vec<Row> {
        let (Some(std), Some(fej), Some(inv)) = (
            self.variant(Linearization::Standard),
            self.variant(Linearization::FirstEstimates),
            self.variant(Linearization::RightInvariant),
        ) else {
            return Vec::new();
        };
        let at = format!("{} m loop", self.loop_length_m);
        vec![
            Row::new(
                "F7",
                &format!("{at}: last-third mean NEES, standard / FEJ / invariant"),
                "the first exit",
                format!(
                    "{:.2} / {:.2} / {:.2}",
                    std.last_third_mean_nees, fej.last_third_mean_nees, inv.last_third_mean_nees
                ),
                Measured::Value(std.last_third_mean_nees),
                Target::Above(fixed(self.band.1, 3)),
            )
            .named("standard"),
            Row::new(
                "F7",
                &format!("{at}: right-invariant, fraction of steps inside the band"),
                "helps a great deal",
                format!(
                    "{} (standard {:.3})",
                    decimals_against(inv.inside_fraction, INVARIANT_INSIDE_AT_LEAST, 3),
                    std.inside_fraction
                ),
                Measured::Value(inv.inside_fraction),
                Target::AtLeast(fixed(INVARIANT_INSIDE_AT_LEAST, 2)),
            ),
            Row::new(
                "F7",
                &format!("{at}: first estimates, excess of the last-third mean over 3"),
                "helps a great deal",
                format!(
                    "{:.2} vs standard {:.2} (ratio {:.2})",
                    fej.excess(),
                    std.excess(),
                    fej.excess() / std.excess()
                ),
                Measured::Value(fej.excess() / std.excess()),
                Target::AtMost(num(0.5)),
            )
            .named("ratio"),
            Row::new(
                "F7",
                "exercise 8: shortest loop at which the invariant filter's last-third mean leaves too (m)",
                "the residue",
                if self.invariant_leaving_loop_m.is_finite() {
                    format!("{}", self.invariant_leaving_loop_m)
                } else {
                    format!("none up to {} m", self.invariant_sweep.to_m)
                },
                Measured::Value(self.invariant_leaving_loop_m),
                Target::Above(num(self.loop_length_m)),
            ),
        ]
    }
}

/// F7's cells: every variant's batches on the loop, then exercise 8's sweep of the
/// invariant filter (stopped after the first loop whose median leaves the band).
pub(crate) type F7Plan = Chain<NeesListPlan, LoopSweepPlan>;

/// F7's plan; see [`f7`].
///
/// # Errors
/// Returns the NEES lab's [`SlamError`] for a setup it refuses.
pub(crate) fn f7_plan(
    world: &WorldConfig,
    setup: F4Setup,
    loop_length_m: f64,
    sweep: LoopSweep,
) -> Result<F7Plan, SlamError> {
    let mut fixed = Vec::new();
    for lin in F7_VARIANTS {
        for b in 1..=setup.batches as u64 {
            fixed.push(nees_batch_config(world, loop_length_m, setup.runs, setup.laps, b, lin));
        }
    }
    let sweep = LoopLengthSweepConfig {
        world: world.clone(),
        sweep,
        runs: setup.runs,
        laps: setup.laps,
        batches: setup.sweep_batches,
        first_seed: 1,
        linearization: Linearization::RightInvariant,
        stop: SweepStop::MedianAbove,
    };
    Ok(Chain::new(NeesListPlan::new(fixed)?, LoopSweepPlan::new(sweep)?))
}

impl F7 {
    /// F7 from its finished plan.
    pub(crate) fn from_plan(setup: F4Setup, loop_length_m: f64, sweep: LoopSweep, plan: &F7Plan) -> F7 {
        let band = mean_chi2_band(setup.runs, 3, 0.95);
        let variants = F7_VARIANTS
            .iter()
            .zip(plan.first.runs.chunks(setup.batches.max(1)))
            .map(|(&lin, runs)| {
                let last: Vec<f64> = runs.iter().map(|r| r.last_third_mean).collect();
                let inside: Vec<f64> = runs.iter().map(|r| r.inside_fraction).collect();
                F7Variant {
                    linearization: lin,
                    last_third_mean_nees: median(&last),
                    inside_fraction: median(&inside),
                    last_third_by_batch: last,
                    inside_by_batch: inside,
                }
            })
            .collect();
        let invariant_sweep_nees: Vec<SweepPoint> = plan
            .second
            .points()
            .iter()
            .map(|p| SweepPoint { loop_length_m: p.loop_length_m, last_third_mean_nees: p.last_third_mean.median })
            .collect();
        let leaving = invariant_sweep_nees
            .last()
            .filter(|p| p.last_third_mean_nees > band.1)
            .map_or(f64::INFINITY, |p| p.loop_length_m);
        F7 {
            loop_length_m,
            batches: setup.batches,
            sweep_batches: setup.sweep_batches,
            band,
            variants,
            invariant_leaving_loop_m: leaving,
            invariant_sweep_nees,
            invariant_sweep: sweep,
        }
    }
}

/// F7 on a loop of `loop_length_m`, over `setup.batches` batches of `setup.runs` runs, and
/// exercise 8's `sweep` over `setup.sweep_batches` batches.
///
/// # Errors
/// Returns the NEES lab's [`SlamError`] for a setup it refuses (or an empty sweep).
pub fn f7(world: &WorldConfig, setup: F4Setup, loop_length_m: f64, sweep: LoopSweep) -> Result<F7, SlamError> {
    let plan = Stepper::new(f7_plan(world, setup, loop_length_m, sweep)?).run_to_end()?;
    Ok(F7::from_plan(setup, loop_length_m, sweep, &plan))
}
