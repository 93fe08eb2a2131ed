//! F3, the loop closure: Rusty "sees a west beacon it has not measured in a hundred
//! steps, and the pose uncertainty collapses by a factor of about five in a handful of
//! frames". A re-sighting is a west landmark matched again at least [`F3_BLIND_STEPS`]
//! frames after it was last measured (a west beacon first seen on the way back is born
//! then, not re-sighted), and the collapse is read over the [`F3_WINDOW`] frames from it.

use serde::{Deserialize, Serialize};

use super::f1_ablation::{missed, target};
use super::f2_floors::CLUSTER_SPLIT_X;
use super::table::{Measured, Row};
use crate::labs::chapter;
use crate::labs::chunked::{slowest_first, Cell, Plan, Stepper};
use crate::labs::{pose_sigma, LoopConfig, LoopLab, LoopSnapshot};
use crate::sim::WorldConfig;
use crate::stats::median;
use crate::{Event, SlamError};

/// Frames since a west landmark was last measured for its next match to count as the
/// re-sighting ("a hundred steps", read as at least 80).
pub const F3_BLIND_STEPS: usize = 80;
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
    /// Per seed: the frames since the re-sighted landmark was last measured (0 if none).
    pub frames_without_west: Vec<usize>,
    /// The median of `factors` over seeds.
    pub collapse_factor: f64,
}

impl F3 {
    /// F3's row of the figure table, with the factor of `seed` (the loop lab's default
    /// seed, when it is one of F3's) beside the median.
    pub fn rows(&self, seed: Option<u64>) -> Vec<Row> {
        let at = seed
            .and_then(|s| {
                self.factors.get(usize::try_from(s).ok()?.checked_sub(1)?).map(|x| format!("seed {s}: {x:.2}; "))
            })
            .unwrap_or_default();
        let blind = median(&self.frames_without_west.iter().map(|&b| b as f64).collect::<Vec<_>>());
        vec![Row::new(
            "F3",
            &format!("pose-σ collapse at loop closure (median of {} seeds)", self.seeds),
            &format!("≈ {}", chapter::COLLAPSE_FACTOR.chapter),
            format!(
                "{:.2} ({at}the west beacon re-sighted after a median of {blind} frames unmeasured, at least {F3_BLIND_STEPS}{})",
                self.collapse_factor,
                missed(&chapter::COLLAPSE_FACTOR, self.collapse_factor)
            ),
            Measured::Value(self.collapse_factor),
            target(&chapter::COLLAPSE_FACTOR),
        )]
    }
}

/// Where one seed's search for the closure stands.
#[derive(Debug, Clone, Copy)]
enum Closure {
    /// Looking for the re-sighting.
    Searching,
    /// Re-sighted at `at` a landmark last measured `blind` frames before, with σ `before`
    /// just before; the smallest σ so far and the frames of the window left.
    Window { before: f64, min: f64, left: usize, at: usize, blind: usize },
    /// The factor (NaN if no closure happened), the frame of the re-sighting and the
    /// frames since that landmark was measured before it (0 and 0).
    Done { factor: f64, at: usize, blind: usize },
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
    /// The frames since the re-sighted landmark was measured before it (0 if none).
    pub blind: usize,
}

/// One seed of F3, frame by frame.
#[derive(Debug, Clone)]
pub(crate) struct ClosureCell {
    lab: LoopLab,
    west: Vec<bool>,
    limit: usize,
    prev: LoopSnapshot,
    /// Per beacon (= landmark id), the last frame that measured it (born or matched).
    measured_at: Vec<Option<usize>>,
    state: Closure,
}

impl ClosureCell {
    fn new(world: &WorldConfig, seed: u64) -> Result<Self, SlamError> {
        let lab = LoopLab::new(LoopConfig { world: world.clone(), seed, diagonal_only: false })?;
        let limit = 3 * world.steps_per_lap();
        let prev = lab.snapshot();
        let state =
            if prev.step < limit { Closure::Searching } else { Closure::Done { factor: f64::NAN, at: 0, blind: 0 } };
        Ok(ClosureCell {
            west: world.beacons.iter().map(|b| b[0] < CLUSTER_SPLIT_X).collect(),
            lab,
            limit,
            prev,
            measured_at: vec![None; world.beacons.len()],
            state,
        })
    }

    fn frame(&mut self) {
        self.state = match self.state {
            Closure::Searching => {
                let s = self.lab.step(1);
                // The longest a west landmark matched this frame had gone unmeasured.
                let mut blind = None;
                for e in &s.events {
                    let (Event::Matched { landmark, .. } | Event::Born { landmark }) = *e else { continue };
                    let Some(last) = self.measured_at.get_mut(landmark as usize) else { continue };
                    if matches!(e, Event::Matched { .. }) && self.west[landmark as usize] {
                        let gap = last.map_or(0, |l| s.step - l);
                        blind = blind.max(Some(gap));
                    }
                    *last = Some(s.step);
                }
                if let Some(blind) = blind.filter(|&b| b >= F3_BLIND_STEPS) {
                    let (before, min, at) = (self.prev.pose_sigma_m, s.pose_sigma_m, s.step);
                    match F3_WINDOW - 1 {
                        0 => Closure::Done { factor: before / min, at, blind },
                        left => Closure::Window { before, min, left, at, blind },
                    }
                } else {
                    self.prev = s;
                    if self.prev.step < self.limit {
                        Closure::Searching
                    } else {
                        Closure::Done { factor: f64::NAN, at: 0, blind: 0 }
                    }
                }
            }
            Closure::Window { before, min, left, at, blind } => {
                self.lab.step(1);
                let min = min.min(pose_sigma(self.lab.filter()));
                match left - 1 {
                    0 => Closure::Done { factor: before / min, at, blind },
                    left => Closure::Window { before, min, left, at, blind },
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
            Closure::Done { factor, at, blind } => ClosureRun { factor, at, blind },
            _ => ClosureRun { factor: f64::NAN, at: 0, blind: 0 },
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
    frames_without_west: Vec<usize>,
}

/// F3's plan on `world` over seeds `1..=seeds`.
///
/// # Errors
/// Returns the loop lab's [`SlamError`] if `world` is not a valid world.
pub(crate) fn f3_plan(world: &WorldConfig, seeds: usize) -> Result<F3Plan, SlamError> {
    world.validate()?;
    Ok(F3Plan {
        world: world.clone(),
        seeds,
        next: 1,
        factors: Vec::new(),
        closure_steps: Vec::new(),
        frames_without_west: Vec::new(),
    })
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
        self.frames_without_west.push(run.blind);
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
            frames_without_west: plan.frames_without_west.clone(),
        }
    }
}

/// The pose σ on the last frame before the first re-sighting (a `Matched` event) of a
/// west landmark last measured at least [`F3_BLIND_STEPS`] frames before, over the
/// smallest pose σ of the [`F3_WINDOW`] frames from the re-sighting on; the median over
/// seeds `1..=seeds`.
///
/// # Errors
/// Returns the labs' [`SlamError`] if `world` is not a valid world.
pub fn f3(world: &WorldConfig, seeds: usize) -> Result<F3, SlamError> {
    Ok(F3::from_plan(&Stepper::new(f3_plan(world, seeds)?).run_to_end()?))
}
