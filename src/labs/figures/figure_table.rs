//! The figure table computed in small chunks: F1 … F7 one after the other, each figure's
//! rows filled in as soon as it is done, with the progress of the whole — what a page's
//! worker steps to reproduce the README's table in the reader's browser.
//!
//! It is the only way the figures are computed: [`super::compute`] (and so
//! `chapter_figures`) runs a [`FigureTable`] to its end, so the table a page fills and
//! the README's are the same code and, at the same [`FigureSetup`], the same bits.
//! [`FigureSetup::quick`] is a smaller Monte Carlo for a quick look; its rows say so
//! ([`FigureTable::is_quick`]) and are not the README's numbers.

use super::f2_floors::{f2_plan, F2Plan};
use super::f3_collapse::{f3_plan, F3Plan};
use super::f4_nees::{f4_plan, F4Plan, LoopSweep};
use super::f5_association::{f5_plan, F5Plan};
use super::f7_exits::{f7_plan, F7Plan};
use super::table::Row;
use super::{f1_pool, f6, FigureSetup, Figures, F1, F2, F3, F4, F5, F5_GATES, F6, F6_COUNTS, F7};
use crate::labs::chunked::{Plan, Stepper, PROGRESS_BEFORE_END};
use crate::labs::seed_pool::SeedPoolPlan;
use crate::sim::WorldConfig;
use crate::SlamError;

/// The figures in the order the table computes and prints them.
pub const FIGURE_NAMES: [&str; 7] = ["F1", "F2", "F3", "F4", "F5", "F6", "F7"];

/// One figure's stepped plan.
#[derive(Debug, Clone)]
struct Stage<P: Plan> {
    stepper: Stepper<P>,
}

impl<P: Plan> Stage<P> {
    fn new(plan: P) -> Self {
        Stage { stepper: Stepper::new(plan) }
    }
    /// Runs about `budget` units; returns the units used.
    fn run(&mut self, budget: usize) -> Result<usize, SlamError> {
        let before = self.stepper.units_done();
        self.stepper.advance(budget)?;
        Ok((self.stepper.units_done() - before) as usize)
    }
}

/// The figures done so far.
#[derive(Debug, Clone, Default)]
struct Done {
    f1: Option<F1>,
    f2: Option<F2>,
    f3: Option<F3>,
    f4: Option<F4>,
    f5: Option<F5>,
    f6: Option<F6>,
    f7: Option<F7>,
}

/// The figure table in chunks (see the module docs).
#[derive(Debug, Clone)]
pub struct FigureTable {
    world: WorldConfig,
    setup: FigureSetup,
    f1: Stage<SeedPoolPlan>,
    f2: Stage<F2Plan>,
    f3: Stage<F3Plan>,
    f4: Stage<F4Plan>,
    f5: Stage<F5Plan>,
    /// Built for F4's estimate of its size until F4 is done, then for real.
    f7: Stage<F7Plan>,
    f7_final: bool,
    done: Done,
    rows: Vec<Row>,
    progress: f64,
}

/// F7's loop and exercise 8's sweep, given the loop at which F4's filter leaves.
fn f7_loop(setup: &FigureSetup, leaving_m: f64) -> (f64, LoopSweep) {
    let at = if leaving_m.is_finite() { leaving_m } else { setup.f4.long_loop_m };
    let sweep =
        LoopSweep { from_m: at + setup.f7_sweep_step_m, to_m: setup.f7_sweep_to_m, step_m: setup.f7_sweep_step_m };
    (at, sweep)
}

fn f7_stage(world: &WorldConfig, setup: &FigureSetup, leaving_m: f64) -> Result<Stage<F7Plan>, SlamError> {
    let (at, sweep) = f7_loop(setup, leaving_m);
    Ok(Stage::new(f7_plan(world, f7_setup(setup), at, sweep)?))
}

fn f7_setup(setup: &FigureSetup) -> super::F4Setup {
    super::F4Setup { batches: setup.f7_batches, ..setup.f4 }
}

impl FigureTable {
    /// A table with nothing computed yet, on `world` at the Monte-Carlo sizes `setup`.
    /// Every figure's setup is checked here (F7's against F4's long loop, its fallback).
    ///
    /// # Errors
    /// The first [`SlamError`] a figure's plan gives for `world` or `setup` (an invalid
    /// world, a seed or batch count out of range, an empty sweep).
    pub fn new(world: &WorldConfig, setup: FigureSetup) -> Result<Self, SlamError> {
        Ok(FigureTable {
            f1: Stage::new(SeedPoolPlan::new(f1_pool(world, setup.f1_seeds))?),
            f2: Stage::new(f2_plan(world, setup.f2_seeds)?),
            f3: Stage::new(f3_plan(world, setup.f3_seeds)?),
            f4: Stage::new(f4_plan(world, setup.f4)?),
            f5: Stage::new(f5_plan(
                world,
                setup.f5_seeds,
                &F5_GATES,
                setup.f5_clutter_rate,
                setup.f5_clutter_steps,
                setup.f5_clutter_sweep_seeds,
            )?),
            f7: f7_stage(world, &setup, f64::INFINITY)?,
            f7_final: false,
            world: world.clone(),
            setup,
            done: Done::default(),
            rows: Vec::new(),
            progress: 0.0,
        })
    }

    /// The Monte-Carlo sizes the table runs at.
    pub fn setup(&self) -> &FigureSetup {
        &self.setup
    }

    /// Whether the table runs at sizes other than the README's ([`FigureSetup::default`]):
    /// its rows are then not the README's numbers.
    pub fn is_quick(&self) -> bool {
        self.setup != FigureSetup::default()
    }

    /// Does about `budget` work units (frames of simulated runs, a poisoned web's weighted
    /// by its map; F6's timed measurement, a few milliseconds, counts none and is done
    /// whole, timed by `clock` in ms) and returns the progress in [0, 1]: 1 exactly when
    /// every figure is done.
    /// Every figure that completes appends its rows ([`FigureTable::rows`]).
    ///
    /// # Errors
    /// A figure's [`SlamError`] (none for a table that was built: every plan was checked).
    pub fn advance(&mut self, budget: usize, clock: &mut dyn FnMut() -> f64) -> Result<f64, SlamError> {
        let mut left = budget;
        loop {
            let used = match self.next_figure() {
                None => break,
                Some(0) => self.f1.run(left)?,
                Some(1) => self.f2.run(left)?,
                Some(2) => self.f3.run(left)?,
                Some(3) => self.f4.run(left)?,
                Some(4) => self.f5.run(left)?,
                Some(5) => {
                    let f = f6(&F6_COUNTS, clock)?;
                    self.rows.extend(f.rows());
                    self.done.f6 = Some(f);
                    continue;
                }
                Some(_) => self.f7.run(left)?,
            };
            left -= used.min(left);
            let finished = self.collect()?;
            // A stage stops short of the budget only when it is done (or, defensively,
            // when it did nothing).
            if !finished && (left == 0 || used == 0) {
                break;
            }
        }
        self.update_progress();
        Ok(self.progress)
    }

    /// Runs every figure to its end (F6 timed by `clock`, ms) and returns them.
    ///
    /// # Errors
    /// As [`FigureTable::advance`].
    pub fn run_to_end(mut self, clock: &mut dyn FnMut() -> f64) -> Result<Figures, SlamError> {
        while !self.is_done() {
            self.advance(usize::MAX, clock)?;
        }
        self.figures().ok_or(SlamError::InvalidConfig { field: "setup", reason: "a figure is missing".into() })
    }

    /// The first figure not done yet (its index in [`FIGURE_NAMES`]).
    fn next_figure(&self) -> Option<usize> {
        let d = &self.done;
        [d.f1.is_some(), d.f2.is_some(), d.f3.is_some(), d.f4.is_some(), d.f5.is_some(), d.f6.is_some(), d.f7.is_some()]
            .iter()
            .position(|done| !done)
    }

    /// Turns a finished stage into its figure and rows; true if one did.
    fn collect(&mut self) -> Result<bool, SlamError> {
        let s = self.setup;
        let rows = match self.next_figure() {
            Some(0) if self.f1.stepper.is_done() => {
                let f = F1::from_pool(&self.f1.stepper.plan.result())
                    .ok_or(SlamError::InvalidConfig { field: "f1_seeds", reason: "no seed was run".into() })?;
                let rows = f.rows();
                self.done.f1 = Some(f);
                rows
            }
            Some(1) if self.f2.stepper.is_done() => {
                let f = F2::from_plan(&self.f2.stepper.plan);
                let rows = f.rows(self.done.f1.and_then(|f| f.default_seed));
                self.done.f2 = Some(f);
                rows
            }
            Some(2) if self.f3.stepper.is_done() => {
                let f = F3::from_plan(&self.f3.stepper.plan);
                let rows = f.rows(self.done.f1.and_then(|f| f.default_seed));
                self.done.f3 = Some(f);
                rows
            }
            Some(3) if self.f4.stepper.is_done() => {
                let f = F4::from_plan(s.f4, &self.f4.stepper.plan);
                // F7 drives the loop F4 found.
                self.f7 = f7_stage(&self.world, &s, f.shortest_leaving_loop_m)?;
                self.f7_final = true;
                let rows = f.rows();
                self.done.f4 = Some(f);
                rows
            }
            Some(4) if self.f5.stepper.is_done() => {
                let f = F5::from_plan(&self.f5.stepper.plan);
                let rows = f.rows();
                self.done.f5 = Some(f);
                rows
            }
            Some(6) if self.f7_final && self.f7.stepper.is_done() => {
                let leaving = self.done.f4.as_ref().map_or(f64::INFINITY, |f| f.shortest_leaving_loop_m);
                let (at, sweep) = f7_loop(&s, leaving);
                let f = F7::from_plan(f7_setup(&s), at, sweep, &self.f7.stepper.plan);
                let rows = f.rows();
                self.done.f7 = Some(f);
                rows
            }
            _ => return Ok(false),
        };
        self.rows.extend(rows);
        Ok(true)
    }

    fn update_progress(&mut self) {
        if self.is_done() {
            self.progress = 1.0;
            return;
        }
        let stages = [
            (self.f1.stepper.units_done(), self.f1.stepper.remaining_units()),
            (self.f2.stepper.units_done(), self.f2.stepper.remaining_units()),
            (self.f3.stepper.units_done(), self.f3.stepper.remaining_units()),
            (self.f4.stepper.units_done(), self.f4.stepper.remaining_units()),
            (self.f5.stepper.units_done(), self.f5.stepper.remaining_units()),
            (self.f7.stepper.units_done(), self.f7.stepper.remaining_units()),
        ];
        let done: u64 = stages.iter().map(|s| s.0).sum();
        let total: u64 = done + stages.iter().map(|s| s.1).sum::<u64>();
        let raw = if total == 0 { 0.0 } else { done as f64 / total as f64 };
        self.progress = self.progress.max(raw.min(PROGRESS_BEFORE_END));
    }

    /// Every figure is done.
    pub fn is_done(&self) -> bool {
        self.done.f7.is_some()
    }

    /// Work units done over the estimate of all of them, never decreasing.
    pub fn progress(&self) -> f64 {
        self.progress
    }

    /// The rows of the figures done so far, in the table's order.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// The figure under way ("F1" … "F7"); `None` once every figure is done.
    pub fn current_figure(&self) -> Option<&'static str> {
        self.next_figure().map(|i| FIGURE_NAMES[i])
    }

    /// The progress of the figure under way alone, in [0, 1] (its own estimate: F5's
    /// clutter sweep learns the cost of its runs as it goes, so the table's overall
    /// progress moves slowly there); 1 once every figure is done.
    pub fn figure_progress(&self) -> f64 {
        match self.next_figure() {
            Some(0) => self.f1.stepper.progress(),
            Some(1) => self.f2.stepper.progress(),
            Some(2) => self.f3.stepper.progress(),
            Some(3) => self.f4.stepper.progress(),
            Some(4) => self.f5.stepper.progress(),
            Some(5) => 0.0,
            Some(_) => self.f7.stepper.progress(),
            None => 1.0,
        }
    }

    /// The names of the figures done so far, in order.
    pub fn figures_done(&self) -> Vec<&'static str> {
        FIGURE_NAMES[..self.next_figure().unwrap_or(FIGURE_NAMES.len())].to_vec()
    }

    /// Every figure, once the table is done.
    pub fn figures(&self) -> Option<Figures> {
        let d = self.done.clone();
        Some(Figures {
            world: self.world.clone(),
            f1: d.f1?,
            f2: d.f2?,
            f3: d.f3?,
            f4: d.f4?,
            f5: d.f5?,
            f6: d.f6?,
            f7: d.f7?,
        })
    }
}
