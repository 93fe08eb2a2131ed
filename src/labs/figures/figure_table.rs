//! The figure table computed in small chunks: F1 … F7 one after the other, each figure's
//! rows filled in as soon as it is done, with the progress of the whole — what a page's
//! worker steps to reproduce the README's table in the reader's browser.
//!
//! It is the only way the figures are computed: [`super::compute`] (and so
//! `chapter_figures`) runs a [`FigureTable`] to its end, so the table a page fills and
//! the README's are the same code and, at the same [`FigureSetup`], the same bits.
//! [`FigureSetup::quick`] is a smaller Monte Carlo for a quick look; its rows say so
//! ([`FigureTable::is_quick`]) and are not the README's numbers.

use serde::{Deserialize, Serialize};

use super::f2_floors::{f2_plan, F2Plan};
use super::f3_collapse::{f3_plan, ClosureCell, ClosureRun, F3Plan};
use super::f4_nees::{f4_plan, F4Plan, LoopSweep};
use super::f5_association::{f5_plan, F5Plan};
use super::f7_exits::{f7_plan, F7Plan};
use super::table::Row;
use super::{f1_pool, f6, FigureSetup, Figures, F1, F2, F3, F4, F5, F5_GATES, F6, F6_COUNTS, F7};
use crate::labs::chunked::{
    fingerprint, moved_on, Cell, LoopCell, LoopRun, Merger, Plan, Share, ShareResult, ShareRunner, Stepper, WebCell,
    WebRun,
};
use crate::labs::loop_sweep::{NeesCell, NeesRun};
use crate::labs::seed_pool::SeedPoolPlan;
use crate::labs::{ScalingConfig, ScalingMeter};
use crate::sim::WorldConfig;
use crate::SlamError;

/// The figures in the order the table computes and prints them.
pub const FIGURE_NAMES: [&str; 7] = ["F1", "F2", "F3", "F4", "F5", "F6", "F7"];

/// F6's measurement as a cell: one unit of work, done whole.
#[derive(Debug, Clone)]
pub(crate) struct F6Cell {
    f6: Option<F6>,
}

impl Cell for F6Cell {
    type Output = F6;
    fn run(&mut self, budget: usize, clock: &mut dyn FnMut() -> f64) -> usize {
        if self.f6.is_some() || budget == 0 {
            return 0;
        }
        // The table checked the meter's setup when it was built.
        self.f6 = Some(f6(&F6_COUNTS, clock).unwrap_or(F6 { points: Vec::new() }));
        1
    }
    fn remaining(&self) -> u64 {
        u64::from(self.f6.is_none())
    }
    fn output(&self) -> F6 {
        self.f6.clone().unwrap_or(F6 { points: Vec::new() })
    }
}

/// A cell of any figure. (One lives at a time per runner: its variants' sizes differ
/// little against the labs they hold on the heap.)
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub(crate) enum TableCell {
    Loop(LoopCell),
    Closure(ClosureCell),
    Nees(NeesCell),
    Web(WebCell),
    F6(F6Cell),
}

/// What a cell of the figure table gives: the output of its figure's kind of cell.
/// Serialized as `{ "loop": … }`, `{ "closure": … }`, `{ "nees": … }`, `{ "web": … }` or
/// `{ "f6": … }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub enum TableRun {
    /// A loop lab's run (F1, F2).
    Loop(LoopRun),
    /// F3's run to the closure.
    Closure(ClosureRun),
    /// A batch of M NEES runs (F4, F7).
    Nees(NeesRun),
    /// A poisoned web's run (F5).
    Web(WebRun),
    /// F6's measurement.
    F6(F6),
}

impl Cell for TableCell {
    type Output = TableRun;
    fn run(&mut self, budget: usize, clock: &mut dyn FnMut() -> f64) -> usize {
        match self {
            TableCell::Loop(c) => c.run(budget, clock),
            TableCell::Closure(c) => c.run(budget, clock),
            TableCell::Nees(c) => c.run(budget, clock),
            TableCell::Web(c) => c.run(budget, clock),
            TableCell::F6(c) => c.run(budget, clock),
        }
    }
    fn remaining(&self) -> u64 {
        match self {
            TableCell::Loop(c) => c.remaining(),
            TableCell::Closure(c) => c.remaining(),
            TableCell::Nees(c) => c.remaining(),
            TableCell::Web(c) => c.remaining(),
            TableCell::F6(c) => c.remaining(),
        }
    }
    fn output(&self) -> TableRun {
        match self {
            TableCell::Loop(c) => TableRun::Loop(c.output()),
            TableCell::Closure(c) => TableRun::Closure(c.output()),
            TableCell::Nees(c) => TableRun::Nees(c.output()),
            TableCell::Web(c) => TableRun::Web(c.output()),
            TableCell::F6(c) => TableRun::F6(c.output()),
        }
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

/// F7's loop and exercise 8's sweep, given the loop at which F4's filter leaves.
fn f7_loop(setup: &FigureSetup, leaving_m: f64) -> (f64, LoopSweep) {
    let at = if leaving_m.is_finite() { leaving_m } else { setup.f4.long_loop_m };
    (at, f7_sweep(setup, at))
}

/// Exercise 8's sweep from F7's loop `at`.
fn f7_sweep(setup: &FigureSetup, at: f64) -> LoopSweep {
    LoopSweep { from_m: at + setup.f7_sweep_step_m, to_m: setup.f7_sweep_to_m, step_m: setup.f7_sweep_step_m }
}

fn f7_setup(setup: &FigureSetup) -> super::F4Setup {
    super::F4Setup { batches: setup.f7_batches, ..setup.f4 }
}

/// F7's plan on the loop `at`.
fn f7_at(world: &WorldConfig, setup: &FigureSetup, at: f64) -> Result<F7Plan, SlamError> {
    f7_plan(world, f7_setup(setup), at, f7_sweep(setup, at))
}

/// The table's parts, in the order of their cells' indices: F1's, F2's, F3's, F4's,
/// F5's, F6's one, then F7's once its loop is known.
const PARTS: usize = 7;

/// Every figure's cells as one plan: the figures one after the other, in the table's
/// order; F7's cells are candidates once F4 is done (they drive the loop F4 finds), or
/// from the start when the plan is built for a known F7 loop (a share of them).
#[derive(Debug, Clone)]
pub(crate) struct TablePlan {
    world: WorldConfig,
    setup: FigureSetup,
    f1: SeedPoolPlan,
    f2: F2Plan,
    f3: F3Plan,
    f4: F4Plan,
    f5: F5Plan,
    /// F7 on its loop, once known.
    f7: Option<(f64, F7Plan)>,
    /// F7 on F4's long loop, its fallback: the estimate of F7's size until its loop is
    /// known.
    f7_estimate: F7Plan,
    done: Done,
    rows: Vec<Row>,
    /// Estimated units of the cells taken, per part.
    taken_units: [u64; PARTS],
}

impl TablePlan {
    fn new(world: &WorldConfig, setup: FigureSetup, f7_loop_m: Option<f64>) -> Result<Self, SlamError> {
        // F6's meter, checked here so that its cell cannot fail.
        ScalingMeter::new(ScalingConfig { landmark_counts: F6_COUNTS.to_vec(), updates_per_point: 5, seed: 1 })?;
        let f7 = match f7_loop_m {
            Some(at) => Some((at, f7_at(world, &setup, at)?)),
            None => None,
        };
        Ok(TablePlan {
            f1: SeedPoolPlan::new(f1_pool(world, setup.f1_seeds))?,
            f2: f2_plan(world, setup.f2_seeds)?,
            f3: f3_plan(world, setup.f3_seeds)?,
            f4: f4_plan(world, setup.f4)?,
            f5: f5_plan(
                world,
                setup.f5_seeds,
                &F5_GATES,
                setup.f5_clutter_rate,
                setup.f5_clutter_steps,
                setup.f5_clutter_sweep_seeds,
            )?,
            f7_estimate: f7_at(world, &setup, f7_loop(&setup, f64::INFINITY).0)?,
            f7,
            world: world.clone(),
            setup,
            done: Done::default(),
            rows: Vec::new(),
            taken_units: [0; PARTS],
        })
    }

    /// Where each part's cells start, and the end of the known ones.
    fn offsets(&self) -> [usize; PARTS + 1] {
        let sizes =
            [self.f1.cells(), self.f2.cells(), self.f3.cells(), self.f4.cells(), self.f5.cells(), 1, self.f7_cells()];
        let mut o = [0; PARTS + 1];
        for (k, n) in sizes.iter().enumerate() {
            o[k + 1] = o[k] + n;
        }
        o
    }

    fn f7_cells(&self) -> usize {
        self.f7.as_ref().map_or(0, |(_, p)| p.cells())
    }

    /// The part of cell `index` and its index there.
    fn locate(&self, index: usize) -> Option<(usize, usize)> {
        let o = self.offsets();
        (0..PARTS).find(|&k| index >= o[k] && index < o[k + 1]).map(|k| (k, index - o[k]))
    }

    /// The first figure not done yet (its index in [`FIGURE_NAMES`]).
    fn next_figure(&self) -> Option<usize> {
        let d = &self.done;
        [d.f1.is_some(), d.f2.is_some(), d.f3.is_some(), d.f4.is_some(), d.f5.is_some(), d.f6.is_some(), d.f7.is_some()]
            .iter()
            .position(|done| !done)
    }

    /// Turns every finished part into its figure and rows, in order.
    fn collect(&mut self) {
        while let Some(k) = self.next_figure() {
            let s = self.setup;
            let rows = match k {
                0 if self.f1.next_index().is_none() => {
                    // A built pool has at least one seed.
                    let Some(f) = F1::from_pool(&self.f1.result()) else { return };
                    let rows = f.rows();
                    self.done.f1 = Some(f);
                    rows
                }
                1 if self.f2.next_index().is_none() => {
                    let f = F2::from_plan(&self.f2);
                    let rows = f.rows(self.done.f1.as_ref().and_then(|f| f.default_seed));
                    self.done.f2 = Some(f);
                    rows
                }
                2 if self.f3.next_index().is_none() => {
                    let f = F3::from_plan(&self.f3);
                    let rows = f.rows(self.done.f1.as_ref().and_then(|f| f.default_seed));
                    self.done.f3 = Some(f);
                    rows
                }
                3 if self.f4.next_index().is_none() => {
                    let f = F4::from_plan(s.f4, &self.f4);
                    // F7 drives the loop F4 found (a plan built for a share of F7's cells
                    // knows it already; the merge checks every F7 output's loop).
                    if self.f7.is_none() {
                        let at = f7_loop(&s, f.shortest_leaving_loop_m).0;
                        // F7's setup was checked at its fallback loop; a loop F4 found is
                        // one of F4's sweep, which the NEES lab accepted there.
                        let Ok(plan) = f7_at(&self.world, &s, at) else { return };
                        self.f7 = Some((at, plan));
                    }
                    let rows = f.rows();
                    self.done.f4 = Some(f);
                    rows
                }
                4 if self.f5.next_index().is_none() => {
                    let f = F5::from_plan(&self.f5);
                    let rows = f.rows();
                    self.done.f5 = Some(f);
                    rows
                }
                6 => match &self.f7 {
                    Some((at, plan)) if self.done.f4.is_some() && plan.next_index().is_none() => {
                        let f = F7::from_plan(f7_setup(&s), *at, f7_sweep(&s, *at), plan);
                        let rows = f.rows();
                        self.done.f7 = Some(f);
                        rows
                    }
                    _ => return,
                },
                _ => return,
            };
            self.rows.extend(rows);
        }
    }

    /// F7's loop, once known.
    fn f7_loop_m(&self) -> Option<f64> {
        self.f7.as_ref().map(|(at, _)| *at)
    }

    /// Each part's (units taken, estimate of the units left).
    fn part_units(&self) -> [(u64, u64); PARTS] {
        let left = [
            self.f1.remaining_units(),
            self.f2.remaining_units(),
            self.f3.remaining_units(),
            self.f4.remaining_units(),
            self.f5.remaining_units(),
            u64::from(self.done.f6.is_none()),
            match &self.f7 {
                Some((_, p)) => p.remaining_units(),
                None => self.f7_estimate.remaining_units(),
            },
        ];
        core::array::from_fn(|k| (self.taken_units[k], left[k]))
    }

    /// The progress of the figure under way alone: the units of its cells taken over
    /// those and the estimate of the rest; 1 once every figure is done.
    fn figure_progress(&self) -> f64 {
        match self.next_figure() {
            None => 1.0,
            Some(k) => {
                let (done, left) = self.part_units()[k];
                if done + left == 0 {
                    0.0
                } else {
                    done as f64 / (done + left) as f64
                }
            }
        }
    }

    fn figures(&self) -> Option<Figures> {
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

    fn is_quick(&self) -> bool {
        self.setup != FigureSetup::default()
    }

    fn figures_done(&self) -> Vec<&'static str> {
        FIGURE_NAMES[..self.next_figure().unwrap_or(FIGURE_NAMES.len())].to_vec()
    }
}

impl TablePlan {
    /// Every part's wanted cells (`needed`: only those its part needs for certain) in the
    /// order a pool should start them. F1–F3 first: a few seconds of runs, and the
    /// table's first rows (shown in the table's order) appear at once instead of after
    /// the long figures. Then F4, whose result F7's cells wait for, then F7's, then F5's,
    /// the largest first; F6 last.
    fn listed(&self, needed: bool) -> Vec<usize> {
        let o = self.offsets();
        let mut v = Vec::new();
        macro_rules! part {
            ($k:expr, $plan:expr) => {
                let cells = if needed { $plan.needed() } else { $plan.wanted() };
                v.extend(cells.into_iter().map(|i| i + o[$k]));
            };
        }
        if self.done.f1.is_none() {
            part!(0, self.f1);
        }
        if self.done.f2.is_none() {
            part!(1, self.f2);
        }
        if self.done.f3.is_none() {
            part!(2, self.f3);
        }
        if self.done.f4.is_none() {
            part!(3, self.f4);
        }
        if let Some((_, p)) = &self.f7 {
            if self.done.f7.is_none() {
                part!(6, p);
            }
        }
        if self.done.f5.is_none() {
            part!(4, self.f5);
        }
        if self.done.f6.is_none() {
            v.push(o[5]);
        }
        v
    }
}

impl Plan for TablePlan {
    type Cell = TableCell;

    fn cells(&self) -> usize {
        self.offsets()[PARTS]
    }

    fn cell(&self, index: usize) -> Result<TableCell, SlamError> {
        let Some((k, i)) = self.locate(index) else {
            return Err(SlamError::InvalidConfig {
                field: "cells",
                reason: format!("cell {index} is not a cell of the table yet (F7's are known once F4 is done)"),
            });
        };
        Ok(match k {
            0 => TableCell::Loop(self.f1.cell(i)?),
            1 => TableCell::Loop(self.f2.cell(i)?),
            2 => TableCell::Closure(self.f3.cell(i)?),
            3 => TableCell::Nees(self.f4.cell(i)?),
            4 => TableCell::Web(self.f5.cell(i)?),
            5 => TableCell::F6(F6Cell { f6: None }),
            _ => match &self.f7 {
                Some((_, p)) => TableCell::Nees(p.cell(i)?),
                None => unreachable!("locate finds F7's cells only once F7 is known"),
            },
        })
    }

    fn cell_units(&self, index: usize) -> u64 {
        match self.locate(index) {
            Some((0, i)) => self.f1.cell_units(i),
            Some((1, i)) => self.f2.cell_units(i),
            Some((2, i)) => self.f3.cell_units(i),
            Some((3, i)) => self.f4.cell_units(i),
            Some((4, i)) => self.f5.cell_units(i),
            Some((5, _)) => 1,
            Some((_, i)) => self.f7.as_ref().map_or(0, |(_, p)| p.cell_units(i)),
            None => 0,
        }
    }

    fn next_index(&self) -> Option<usize> {
        let o = self.offsets();
        let k = self.next_figure()?;
        let i = match k {
            0 => self.f1.next_index(),
            1 => self.f2.next_index(),
            2 => self.f3.next_index(),
            3 => self.f4.next_index(),
            4 => self.f5.next_index(),
            5 => Some(0),
            _ => self.f7.as_ref().and_then(|(_, p)| p.next_index()),
        }?;
        Some(o[k] + i)
    }

    fn take(&mut self, index: usize, run: TableRun) {
        let Some((k, i)) = self.locate(index) else { return };
        self.taken_units[k] += self.cell_units(index);
        match (k, run) {
            (0, TableRun::Loop(r)) => self.f1.take(i, r),
            (1, TableRun::Loop(r)) => self.f2.take(i, r),
            (2, TableRun::Closure(r)) => self.f3.take(i, r),
            (3, TableRun::Nees(r)) => self.f4.take(i, r),
            (4, TableRun::Web(r)) => self.f5.take(i, r),
            (5, TableRun::F6(f)) => {
                self.rows.extend(f.rows());
                self.done.f6 = Some(f);
            }
            (6, TableRun::Nees(r)) => {
                if let Some((_, p)) = self.f7.as_mut() {
                    p.take(i, r)
                }
            }
            // `fits` refuses an output of another kind before a merge takes it.
            _ => {}
        }
        self.collect();
    }

    fn remaining_units(&self) -> u64 {
        self.part_units().iter().map(|p| p.1).sum()
    }

    fn wanted(&self) -> Vec<usize> {
        self.listed(false)
    }

    fn needed(&self) -> Vec<usize> {
        self.listed(true)
    }

    fn fits(&self, index: usize, run: &TableRun) -> bool {
        match (self.locate(index), run) {
            (Some((0, i)), TableRun::Loop(r)) => self.f1.fits(i, r),
            (Some((1, i)), TableRun::Loop(r)) => self.f2.fits(i, r),
            (Some((2, i)), TableRun::Closure(r)) => self.f3.fits(i, r),
            (Some((3, i)), TableRun::Nees(r)) => self.f4.fits(i, r),
            (Some((4, i)), TableRun::Web(r)) => self.f5.fits(i, r),
            (Some((5, _)), TableRun::F6(_)) => true,
            (Some((6, i)), TableRun::Nees(r)) => self.f7.as_ref().is_some_and(|(_, p)| p.fits(i, r)),
            _ => false,
        }
    }
}

/// The figure table in chunks (see the module docs).
#[derive(Debug, Clone)]
pub struct FigureTable {
    stepper: Stepper<TablePlan>,
}

impl FigureTable {
    /// A table with nothing computed yet, on `world` at the Monte-Carlo sizes `setup`.
    /// Every figure's setup is checked here (F7's against F4's long loop, its fallback).
    ///
    /// # Errors
    /// The first [`SlamError`] a figure's plan gives for `world` or `setup` (an invalid
    /// world, a seed or batch count out of range, an empty sweep).
    pub fn new(world: &WorldConfig, setup: FigureSetup) -> Result<Self, SlamError> {
        let mut plan = TablePlan::new(world, setup, None)?;
        plan.collect();
        Ok(FigureTable { stepper: Stepper::new(plan) })
    }

    /// The Monte-Carlo sizes the table runs at.
    pub fn setup(&self) -> &FigureSetup {
        &self.stepper.plan.setup
    }

    /// Whether the table runs at sizes other than the README's ([`FigureSetup::default`]):
    /// its rows are then not the README's numbers.
    pub fn is_quick(&self) -> bool {
        self.stepper.plan.is_quick()
    }

    /// Does about `budget` work units (frames of simulated runs, a poisoned web's weighted
    /// by its map; F6's timed measurement, a few milliseconds, counts one and is done
    /// whole, timed by `clock` in ms) and returns the progress in [0, 1]: 1 exactly when
    /// every figure is done.
    /// Every figure that completes appends its rows ([`FigureTable::rows`]).
    ///
    /// # Errors
    /// A figure's [`SlamError`] (none for a table that was built: every plan was checked).
    pub fn advance(&mut self, budget: usize, clock: &mut dyn FnMut() -> f64) -> Result<f64, SlamError> {
        self.stepper.advance_timed(budget, clock)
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

    /// Every figure is done.
    pub fn is_done(&self) -> bool {
        self.stepper.plan.done.f7.is_some()
    }

    /// Work units done over the estimate of all of them, never decreasing.
    pub fn progress(&self) -> f64 {
        self.stepper.progress()
    }

    /// The rows of the figures done so far, in the table's order.
    pub fn rows(&self) -> &[Row] {
        &self.stepper.plan.rows
    }

    /// The figure under way ("F1" … "F7"); `None` once every figure is done.
    pub fn current_figure(&self) -> Option<&'static str> {
        self.stepper.plan.next_figure().map(|i| FIGURE_NAMES[i])
    }

    /// The progress of the figure under way alone, in [0, 1] (its own estimate: F5's
    /// clutter sweep learns the cost of its runs as it goes, so the table's overall
    /// progress moves slowly there); 1 once every figure is done.
    pub fn figure_progress(&self) -> f64 {
        self.stepper.plan.figure_progress()
    }

    /// The names of the figures done so far, in order.
    pub fn figures_done(&self) -> Vec<&'static str> {
        self.stepper.plan.figures_done()
    }

    /// Every figure, once the table is done.
    pub fn figures(&self) -> Option<Figures> {
        self.stepper.plan.figures()
    }

    /// The table's candidate cells known from its setup alone: every figure's but F7's,
    /// whose loop F4 decides (see [`FigureTable::share`]).
    ///
    /// # Errors
    /// As [`FigureTable::new`].
    pub fn cells(world: &WorldConfig, setup: FigureSetup) -> Result<usize, SlamError> {
        Ok(TablePlan::new(world, setup, None)?.cells())
    }

    /// A runner of `share`'s cells alone, for one of several workers, among the cells of
    /// F1–F6 and, given F7's loop (`f7_loop_m`, what [`FigureTableMerge::f7_loop_m`] says
    /// once F4 is merged), F7's after them. Its partial result goes to a
    /// [`FigureTableMerge`].
    ///
    /// # Errors
    /// As [`FigureTable::new`] (and for F7 at `f7_loop_m`), and as [`Share::indices`].
    pub fn share(
        world: &WorldConfig,
        setup: FigureSetup,
        f7_loop_m: Option<f64>,
        share: &Share,
    ) -> Result<FigureTableShare, SlamError> {
        let plan = TablePlan::new(world, setup, f7_loop_m)?;
        Ok(FigureTableShare { inner: ShareRunner::new(plan, "figureTable", fingerprint(&(world, setup)), share)? })
    }
}

/// What a share of the figure table's cells gives, for a [`FigureTableMerge`].
pub type FigureTablePartial = ShareResult<TableRun>;

/// A share of the figure table's cells, run in chunks ([`FigureTable::share`]).
#[derive(Debug, Clone)]
pub struct FigureTableShare {
    inner: ShareRunner<TablePlan>,
}

impl FigureTableShare {
    /// Does about `budget` work units (F6's measurement timed by `clock`, ms) and returns
    /// the progress of the share in [0, 1], 1 exactly when every cell of it is done.
    ///
    /// # Errors
    /// None for a share that was built.
    pub fn advance(&mut self, budget: usize, clock: &mut dyn FnMut() -> f64) -> Result<f64, SlamError> {
        self.inner.advance(budget, clock)
    }
    /// Every cell of the share is done.
    pub fn is_done(&self) -> bool {
        self.inner.is_done()
    }
    /// Work units done over the estimate of the share's, never decreasing.
    pub fn progress(&self) -> f64 {
        self.inner.progress()
    }
    /// Work units done so far.
    pub fn units_done(&self) -> u64 {
        self.inner.units_done()
    }
    /// The share's cells, in the order they run.
    pub fn indices(&self) -> &[usize] {
        self.inner.indices()
    }
    /// The cells finished so far, for the merge.
    pub fn result(&self) -> FigureTablePartial {
        self.inner.result()
    }
}

/// The figure table merged from partial results as they come: each cell's output taken in
/// the table's order as soon as the cells before it are in, so the rows fill figure by
/// figure as the one-worker table's do, and end as its bits. F7's cells are candidates
/// once F4 is merged ([`FigureTableMerge::f7_loop_m`]).
#[derive(Debug, Clone)]
pub struct FigureTableMerge {
    inner: Merger<TablePlan>,
    /// The figure waited for, its progress, and its units taken when that last moved
    /// (`moved_on`): it never goes back while the figure's estimate grows.
    figure: (Option<usize>, f64, u64),
}

impl FigureTableMerge {
    /// A merge that has taken nothing yet.
    ///
    /// # Errors
    /// As [`FigureTable::new`].
    pub fn new(world: &WorldConfig, setup: FigureSetup) -> Result<Self, SlamError> {
        let mut plan = TablePlan::new(world, setup, None)?;
        plan.collect();
        Ok(FigureTableMerge {
            inner: Merger::new(plan, "figureTable", fingerprint(&(world, setup))),
            figure: (Some(0), 0.0, 0),
        })
    }
    /// Takes a partial result and every output the table can take now, in its order.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] (field `partial`), leaving the merge as it was: a
    /// partial of another computation or setup, an index of no cell known (F7's before F4
    /// is merged), or an output that cannot be its cell's (F7's at another loop) or
    /// differs from the one already in.
    pub fn add(&mut self, partial: &FigureTablePartial) -> Result<(), SlamError> {
        self.inner.add(partial)?;
        self.follow_figure();
        Ok(())
    }

    /// Moves the progress of the figure waited for on by what the merge has taken.
    fn follow_figure(&mut self) {
        let next = self.inner.plan.next_figure();
        if next != self.figure.0 {
            self.figure = (next, 0.0, 0);
        }
        if let Some(k) = next {
            let (done, left) = self.inner.plan.part_units()[k];
            let (_, p, last) = &mut self.figure;
            *p = moved_on(*p, last, done, left);
        }
    }
    /// Every figure is done.
    pub fn is_done(&self) -> bool {
        self.inner.is_done()
    }
    /// The loop F7 drives, once F4 is merged: what a share of F7's cells is built for.
    pub fn f7_loop_m(&self) -> Option<f64> {
        self.inner.plan.f7_loop_m()
    }
    /// The cells the table may still need that no partial has brought, in the order a
    /// pool should start them: F4's first (F7's wait for it), then F7's once known, F5's,
    /// and the rest.
    pub fn wanted(&self) -> Vec<usize> {
        self.inner.wanted()
    }
    /// The cells of [`FigureTableMerge::wanted`] the table needs whatever the outputs
    /// still to come (no cell of a sweep's point it may stop before), in the same order.
    pub fn needed(&self) -> Vec<usize> {
        self.inner.needed()
    }
    /// How many candidate cells are known.
    pub fn cells(&self) -> usize {
        self.inner.plan.cells()
    }
    /// Records that cell `index` is under way with `units` done (`None`: no longer).
    pub fn set_running(&mut self, index: usize, units: Option<u64>) {
        self.inner.set_running(index, units)
    }
    /// Work in (and under way) over that and the estimate of the rest, never decreasing,
    /// 1 exactly when every figure is done.
    pub fn progress(&self) -> f64 {
        self.inner.progress()
    }
    /// The rows of the figures done so far, in the table's order.
    pub fn rows(&self) -> &[Row] {
        &self.inner.plan.rows
    }
    /// The figure the merge waits for ("F1" … "F7"); `None` once every figure is done.
    pub fn current_figure(&self) -> Option<&'static str> {
        self.inner.plan.next_figure().map(|i| FIGURE_NAMES[i])
    }
    /// The share of the figure under way that is in, in [0, 1], never decreasing while
    /// that figure is under way (its runs taken over those and the estimate of the rest,
    /// moved on as the table's progress is); 1 once every figure is done.
    pub fn figure_progress(&self) -> f64 {
        match self.figure.0 {
            None => 1.0,
            Some(_) => self.figure.1,
        }
    }
    /// The names of the figures done so far, in order.
    pub fn figures_done(&self) -> Vec<&'static str> {
        self.inner.plan.figures_done()
    }
    /// The figure cell `index` belongs to ("F1" … "F7"); `None` for no cell known.
    pub fn figure_of(&self, index: usize) -> Option<&'static str> {
        self.inner.plan.locate(index).map(|(k, _)| FIGURE_NAMES[k])
    }
    /// Every figure, once the table is done.
    pub fn figures(&self) -> Option<Figures> {
        self.inner.plan.figures()
    }
    /// Whether the table runs at sizes other than the README's.
    pub fn is_quick(&self) -> bool {
        self.inner.plan.is_quick()
    }
    /// Merges `partials` in order (F1–F6's before F7's) and returns every figure.
    ///
    /// # Errors
    /// As [`FigureTableMerge::add`], and [`SlamError::InvalidConfig`] (field `partial`)
    /// naming the first cell needed that no partial holds.
    pub fn merge(
        world: &WorldConfig,
        setup: FigureSetup,
        partials: &[FigureTablePartial],
    ) -> Result<Figures, SlamError> {
        let m = FigureTableMerge::new(world, setup)?;
        let plan = m.inner.merge_all(partials)?;
        plan.figures().ok_or(SlamError::InvalidConfig { field: "partial", reason: "a figure is missing".into() })
    }
}
