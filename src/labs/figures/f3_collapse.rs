//! F3, the loop closure: after the blind return straight the first re-sighting of a
//! west beacon collapses the pose σ by about five.

use serde::{Deserialize, Serialize};

use super::f2_floors::CLUSTER_SPLIT_X;
use super::table::{num, Measured, Row, Target};
use crate::labs::chunked::{slowest_first, Cell, Plan, Stepper};
use crate::labs::{pose_sigma, LoopConfig, LoopLab, LoopSnapshot};
use crate::sim::WorldConfig;
use crate::stats::median;
use crate::{Event, SlamError};

/// Blind frames that must precede the re-sighting.
pub const F3_BLIND_STEPS: usize = 40;
/// Frames after the re-sighting over which the minimum is taken.
pub const F3_WINDOW: usize = 10;

/// F3: the loop closure's collapse of the pose σ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct F3 {
    /// Seeds run.
    pub seeds: usize,
    /// Per seed: σ before / min σ over the next [`F3_WINDOW`] frames (NaN if no closure
    /// happened within three laps).
    pub factors: Vec<f64>,
    /// Per seed: the frame of the re-sighting (0 if none).
    pub closure_steps: Vec<usize>,
    /// The median of `factors` over seeds.
    pub collapse_factor: f64,
}

impl F3 {
    /// F3's row of the figure table.
    pub fn rows(&self) -> Vec<Row> {
        vec![Row::new(
            "F3",
            &format!("pose-σ collapse at loop closure (median of {} seeds)", self.seeds),
            "≈ 5",
            format!("{:.2}", self.collapse_factor),
            Measured::Value(self.collapse_factor),
            Target::AtLeast(num(3.5)),
        )]
    }
}

/// Where one seed's search for the closure stands.
#[derive(Debug, Clone, Copy)]
enum Closure {
    /// Looking for the re-sighting.
    Searching,
    /// Re-sighted at `at` with σ `before` just before; the smallest σ so far and the
    /// frames of the window left.
    Window { before: f64, min: f64, left: usize, at: usize },
    /// The factor (NaN if no closure happened) and the frame of the re-sighting (0).
    Done { factor: f64, at: usize },
}

/// What one seed of F3 gives. Serialized camelCase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct ClosureRun {
    /// σ before / min σ over the next [`F3_WINDOW`] frames (NaN if no closure happened
    /// within three laps).
    pub factor: f64,
    /// The frame of the re-sighting (0 if none).
    pub at: usize,
}

/// One seed of F3, frame by frame.
#[derive(Debug, Clone)]
pub(crate) struct ClosureCell {
    lab: LoopLab,
    west: Vec<bool>,
    limit: usize,
    prev: LoopSnapshot,
    state: Closure,
}

impl ClosureCell {
    fn new(world: &WorldConfig, seed: u64) -> Result<Self, SlamError> {
        let lab = LoopLab::new(LoopConfig { world: world.clone(), seed, diagonal_only: false })?;
        let limit = 3 * world.steps_per_lap();
        let prev = lab.snapshot();
        let state = if prev.step < limit { Closure::Searching } else { Closure::Done { factor: f64::NAN, at: 0 } };
        Ok(ClosureCell {
            west: world.beacons.iter().map(|b| b[0] < CLUSTER_SPLIT_X).collect(),
            lab,
            limit,
            prev,
            state,
        })
    }

    fn frame(&mut self) {
        self.state = match self.state {
            Closure::Searching => {
                let s = self.lab.step(1);
                let resighted = s.events.iter().any(|e| match e {
                    Event::Matched { landmark, .. } => self.west.get(*landmark as usize).copied().unwrap_or(false),
                    _ => false,
                });
                if resighted && self.prev.blind_steps >= F3_BLIND_STEPS {
                    let (before, min, at) = (self.prev.pose_sigma_m, s.pose_sigma_m, s.step);
                    match F3_WINDOW - 1 {
                        0 => Closure::Done { factor: before / min, at },
                        left => Closure::Window { before, min, left, at },
                    }
                } else {
                    self.prev = s;
                    if self.prev.step < self.limit {
                        Closure::Searching
                    } else {
                        Closure::Done { factor: f64::NAN, at: 0 }
                    }
                }
            }
            Closure::Window { before, min, left, at } => {
                self.lab.step(1);
                let min = min.min(pose_sigma(self.lab.filter()));
                match left - 1 {
                    0 => Closure::Done { factor: before / min, at },
                    left => Closure::Window { before, min, left, at },
                }
            }
            done => done,
        }
    }
}

impl Cell for ClosureCell {
    type Output = ClosureRun;
    fn run(&mut self, budget: usize, _: &mut dyn FnMut() -> f64) -> usize {
        let mut used = 0;
        while used < budget && self.remaining() > 0 {
            self.frame();
            used += 1;
        }
        used
    }
    fn remaining(&self) -> u64 {
        match self.state {
            // At most the frames to the limit and a whole window after them.
            Closure::Searching => (self.limit - self.prev.step + F3_WINDOW - 1) as u64,
            Closure::Window { left, .. } => left as u64,
            Closure::Done { .. } => 0,
        }
    }
    fn output(&self) -> ClosureRun {
        match self.state {
            Closure::Done { factor, at } => ClosureRun { factor, at },
            _ => ClosureRun { factor: f64::NAN, at: 0 },
        }
    }
}

/// F3's cells: one [`ClosureCell`] per seed.
#[derive(Debug, Clone)]
pub(crate) struct F3Plan {
    world: WorldConfig,
    seeds: usize,
    next: u64,
    factors: Vec<f64>,
    closure_steps: Vec<usize>,
}

/// F3's plan on `world` over seeds `1..=seeds`.
///
/// # Errors
/// Returns the loop lab's [`SlamError`] if `world` is not a valid world.
pub(crate) fn f3_plan(world: &WorldConfig, seeds: usize) -> Result<F3Plan, SlamError> {
    world.validate()?;
    Ok(F3Plan { world: world.clone(), seeds, next: 1, factors: Vec::new(), closure_steps: Vec::new() })
}

impl Plan for F3Plan {
    type Cell = ClosureCell;
    fn cells(&self) -> usize {
        self.seeds
    }
    fn cell(&self, index: usize) -> Result<ClosureCell, SlamError> {
        ClosureCell::new(&self.world, index as u64 + 1)
    }
    fn cell_units(&self, _: usize) -> u64 {
        // A closure comes within the first lap: a lap per seed is the estimate.
        self.world.steps_per_lap() as u64
    }
    fn next_index(&self) -> Option<usize> {
        (self.next <= self.seeds as u64).then(|| self.next as usize - 1)
    }
    fn take(&mut self, index: usize, run: ClosureRun) {
        self.factors.push(run.factor);
        self.closure_steps.push(run.at);
        self.next = index as u64 + 2;
    }
    fn remaining_units(&self) -> u64 {
        ((self.seeds as u64 + 1).saturating_sub(self.next)) * self.world.steps_per_lap() as u64
    }
    fn wanted(&self) -> Vec<usize> {
        slowest_first(self, self.next as usize - 1..self.seeds)
    }
}

impl F3 {
    /// F3 from its finished plan.
    pub(crate) fn from_plan(plan: &F3Plan) -> F3 {
        F3 {
            seeds: plan.seeds,
            collapse_factor: median(&plan.factors),
            factors: plan.factors.clone(),
            closure_steps: plan.closure_steps.clone(),
        }
    }
}

/// The pose σ on the last frame before the first re-sighting (a `Matched` event) of a west
/// beacon that follows at least [`F3_BLIND_STEPS`] frames without any detection, over the
/// smallest pose σ of the [`F3_WINDOW`] frames from the re-sighting on; the median over
/// seeds `1..=seeds`.
///
/// # Errors
/// Returns the labs' [`SlamError`] if `world` is not a valid world.
pub fn f3(world: &WorldConfig, seeds: usize) -> Result<F3, SlamError> {
    Ok(F3::from_plan(&Stepper::new(f3_plan(world, seeds)?).run_to_end()?))
}
