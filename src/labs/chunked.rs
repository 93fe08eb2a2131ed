//! Long lab computations in small chunks: the seed pools, sweeps and figures are each a
//! *plan* of *cells* — one simulated run each (a loop lab, a NEES lab of M runs, a
//! poisoned web) — that a [`Stepper`] advances by a budget of work units, so that a
//! page's worker can call it in a loop and post the progress.
//!
//! A work unit is about one frame of a small map: a loop lab's frame, one run-step of a
//! NEES lab, and a poisoned web's frame weighted by its map, `1 + (3 + 2N)² / 4096` for N
//! landmarks ([`web_frame_units`]: a web full of clutter pays Θ(N²) per update), so a
//! budget buys roughly even time across the cells. A caller that wants chunks of even
//! duration still adapts the budget to the time the last chunk took. The labs are
//! bit-identical however their frames are chunked, so a runner advanced by any sequence
//! of budgets ends with the bits of one run straight through, natively and in wasm.

use serde::Serialize;

use crate::labs::{LoopLab, LoopSnapshot, NeesLab, PoisonedWeb};
use crate::stats::{mean, median};
use crate::SlamError;

/// One simulated run, done in chunks.
pub(crate) trait Cell: core::fmt::Debug + Clone {
    /// Does about `budget` work units and returns how many it did: more than 0 while
    /// units remain and `budget > 0`, at most `budget` plus one frame's units.
    fn run(&mut self, budget: usize) -> usize;
    /// Work units left.
    fn remaining(&self) -> u64;
}

/// A computation as a sequence of cells, each chosen when the previous one is finished
/// (so a sweep can stop early).
pub(crate) trait Plan {
    /// The kind of cell the plan runs.
    type Cell: Cell;
    /// The next cell, or `None` once the plan is complete. [`Stepper`] calls it only after
    /// it handed the previous cell back through [`Plan::take`].
    ///
    /// # Errors
    /// Returns the lab's [`SlamError`] if a cell cannot be built (plans validate their
    /// setup up front, so this does not happen for a plan that was built).
    fn next_cell(&mut self) -> Result<Option<Self::Cell>, SlamError>;
    /// Records what a finished cell gives.
    fn take(&mut self, cell: Self::Cell);
    /// An estimate of the work units of the cells not yet handed out (an early stop may
    /// make it too large; a plan that decides as it goes may look only one step ahead).
    fn remaining_units(&self) -> u64;
}

/// Runs a [`Plan`] in chunks and tracks its progress.
#[derive(Debug, Clone)]
pub(crate) struct Stepper<P: Plan> {
    /// The plan, with the results of every cell taken so far.
    pub plan: P,
    cell: Option<P::Cell>,
    done: bool,
    units_done: u64,
    progress: f64,
}

impl<P: Plan> Stepper<P> {
    /// A stepper that has run nothing yet.
    pub fn new(plan: P) -> Self {
        Stepper { plan, cell: None, done: false, units_done: 0, progress: 0.0 }
    }

    /// Does about `budget` work units (a poisoned web's last frame may overshoot it;
    /// `budget = 0` only hands finished cells to the plan) and returns the progress in [0,
    /// 1]: 1 exactly when the plan is complete.
    ///
    /// # Errors
    /// Returns the plan's [`SlamError`] if a cell cannot be built.
    pub fn advance(&mut self, budget: usize) -> Result<f64, SlamError> {
        let mut left = budget;
        while !self.done {
            if self.cell.is_none() {
                match self.plan.next_cell()? {
                    Some(c) => self.cell = Some(c),
                    None => {
                        self.done = true;
                        break;
                    }
                }
            }
            let Some(cell) = self.cell.as_mut() else { break };
            if cell.remaining() > 0 {
                if left == 0 {
                    break;
                }
                let used = cell.run(left);
                self.units_done += used as u64;
                left -= used.min(left);
                if used == 0 {
                    // A cell that does nothing with units left would loop forever.
                    break;
                }
            }
            if cell.remaining() == 0 {
                if let Some(c) = self.cell.take() {
                    self.plan.take(c);
                }
            }
        }
        self.update_progress();
        Ok(self.progress)
    }

    /// Runs the plan to its end.
    pub fn run_to_end(mut self) -> Result<P, SlamError> {
        while !self.done {
            self.advance(usize::MAX)?;
        }
        Ok(self.plan)
    }

    /// The plan is complete.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Work units done over the estimate of all of them, never decreasing, below 1 until
    /// the plan is complete.
    pub fn progress(&self) -> f64 {
        self.progress
    }

    /// Work units done so far.
    pub fn units_done(&self) -> u64 {
        self.units_done
    }

    /// An estimate of the work units left: the current cell's and the plan's.
    pub fn remaining_units(&self) -> u64 {
        if self.done {
            0
        } else {
            self.cell.as_ref().map_or(0, Cell::remaining) + self.plan.remaining_units()
        }
    }

    fn update_progress(&mut self) {
        if self.done {
            self.progress = 1.0;
            return;
        }
        let total = self.units_done + self.remaining_units();
        let raw = if total == 0 { 0.0 } else { self.units_done as f64 / total as f64 };
        // Never backwards (an estimate may grow as a sweep decides to go on), never 1
        // before the end.
        self.progress = self.progress.max(raw.min(PROGRESS_BEFORE_END));
    }
}

/// The public face of a chunked computation: a struct wrapping a [`Stepper`] over
/// `$plan`, with `new` (validating through `$plan::new`), `advance`, `is_done`,
/// `progress`, `config` and `result` (reading the plan's `config` field and `result()`)
/// and `run` (all of it at once). `advance:` documents what a work unit is there, `result:`
/// what the result holds before the end; the caller's doc comments go on the struct.
macro_rules! chunked_runner {
    (
        $(#[$meta:meta])*
        pub struct $runner:ident(Stepper<$plan:ident>);
        config: $config:ident, result: $result:ident;
        advance: $advance:literal;
        progress: $progress:literal;
        result: $result_doc:literal;
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone)]
        pub struct $runner {
            stepper: $crate::labs::chunked::Stepper<$plan>,
        }

        impl $runner {
            /// Nothing run yet.
            ///
            /// # Errors
            #[doc = concat!("[`SlamError::InvalidConfig`] as [`", stringify!($config), "::validate`] gives it.")]
            pub fn new(config: $config) -> Result<Self, $crate::SlamError> {
                Ok($runner { stepper: $crate::labs::chunked::Stepper::new($plan::new(config)?) })
            }
            #[doc = $advance]
            ///
            /// Returns the progress in [0, 1], 1 exactly at the end. Cannot fail for a
            /// computation that was built.
            pub fn advance(&mut self, budget: usize) -> Result<f64, $crate::SlamError> {
                self.stepper.advance(budget)
            }
            /// Everything is done.
            pub fn is_done(&self) -> bool {
                self.stepper.is_done()
            }
            #[doc = $progress]
            pub fn progress(&self) -> f64 {
                self.stepper.progress()
            }
            /// The setup.
            pub fn config(&self) -> &$config {
                &self.stepper.plan.config
            }
            #[doc = $result_doc]
            pub fn result(&self) -> $result {
                self.stepper.plan.result()
            }
            #[doc = concat!("Runs the whole computation. Returns the [`SlamError`](crate::SlamError) of [`", stringify!($runner), "::new`].")]
            pub fn run(config: $config) -> Result<$result, $crate::SlamError> {
                Ok($crate::labs::chunked::Stepper::new($plan::new(config)?).run_to_end()?.result())
            }
        }
    };
}
pub(crate) use chunked_runner;

/// The most progress a computation reports before it is complete.
pub(crate) const PROGRESS_BEFORE_END: f64 = 0.999;

// ------------------------------------------------------------------ cells

/// A loop lab driven for `frames` frames, with a snapshot taken at each of `marks`
/// (frame counts in 1..=`frames`; others are dropped).
#[derive(Debug, Clone)]
pub(crate) struct LoopCell {
    /// The lab, after the frames done so far.
    pub lab: LoopLab,
    frames: usize,
    marks: Vec<usize>,
    /// One snapshot per mark reached, in order.
    pub snapshots: Vec<LoopSnapshot>,
    done: usize,
}

impl LoopCell {
    /// `lab` at its start, to be driven `frames` frames, with snapshots at `marks`.
    pub fn new(lab: LoopLab, frames: usize, mut marks: Vec<usize>) -> Self {
        marks.retain(|&m| m > 0 && m <= frames);
        marks.sort_unstable();
        marks.dedup();
        LoopCell { lab, frames, marks, snapshots: Vec::new(), done: 0 }
    }
}

impl Cell for LoopCell {
    fn run(&mut self, budget: usize) -> usize {
        let next_mark = self.marks.get(self.snapshots.len()).copied().unwrap_or(self.frames);
        let k = budget.min(next_mark - self.done);
        if k > 0 {
            self.lab.step(k);
            self.done += k;
        }
        if self.marks.get(self.snapshots.len()) == Some(&self.done) {
            self.snapshots.push(self.lab.snapshot());
        }
        k
    }
    fn remaining(&self) -> u64 {
        (self.frames - self.done) as u64
    }
}

/// A NEES lab run to its end (its config says what it was run for).
#[derive(Debug, Clone)]
pub(crate) struct NeesCell {
    /// The lab.
    pub lab: NeesLab,
}

impl Cell for NeesCell {
    fn run(&mut self, budget: usize) -> usize {
        let before = self.lab.remaining_run_steps();
        self.lab.advance(budget);
        before - self.lab.remaining_run_steps()
    }
    fn remaining(&self) -> u64 {
        self.lab.remaining_run_steps() as u64
    }
}

/// A poisoned web driven for `frames` frames (its config says what it was run for).
#[derive(Debug, Clone)]
pub(crate) struct WebCell {
    /// The lab.
    pub web: PoisonedWeb,
    frames: usize,
    done: usize,
    /// Work units done so far.
    pub units: u64,
}

impl WebCell {
    /// `web` at its start, to be driven `frames` frames.
    pub fn new(web: PoisonedWeb, frames: usize) -> Self {
        WebCell { web, frames, done: 0, units: 0 }
    }
}

/// The work units of one poisoned-web frame over a map of `landmarks`: 1 + (3 + 2N)² /
/// 4096 (rounded down), the frame's fixed cost plus its updates' Θ(N²).
pub(crate) fn web_frame_units(landmarks: usize) -> usize {
    let dim = 3 + 2 * landmarks;
    1 + dim * dim / 4096
}

impl Cell for WebCell {
    fn run(&mut self, budget: usize) -> usize {
        // Frames while the budget lasts: the last may overshoot it by less than a frame.
        let mut used = 0;
        while self.done < self.frames && used < budget {
            used += web_frame_units(self.web.filter().landmark_count());
            // The counters are cumulative: the snapshot of each frame is not needed.
            self.web.step(1);
            self.done += 1;
        }
        self.units += used as u64;
        used
    }
    fn remaining(&self) -> u64 {
        // At the map's size now: an estimate that grows with the map.
        ((self.frames - self.done) * web_frame_units(self.web.filter().landmark_count())) as u64
    }
}

/// Two plans of the same kind of cell, one after the other.
#[derive(Debug, Clone)]
pub(crate) struct Chain<A, B> {
    /// The plan run first.
    pub first: A,
    /// The plan run once the first is complete.
    pub second: B,
    in_second: bool,
}

impl<A, B> Chain<A, B> {
    /// `first`, then `second`.
    pub fn new(first: A, second: B) -> Self {
        Chain { first, second, in_second: false }
    }
}

impl<A: Plan, B: Plan<Cell = A::Cell>> Plan for Chain<A, B> {
    type Cell = A::Cell;
    fn next_cell(&mut self) -> Result<Option<A::Cell>, SlamError> {
        if !self.in_second {
            if let Some(c) = self.first.next_cell()? {
                return Ok(Some(c));
            }
            self.in_second = true;
        }
        self.second.next_cell()
    }
    fn take(&mut self, cell: A::Cell) {
        if self.in_second {
            self.second.take(cell)
        } else {
            self.first.take(cell)
        }
    }
    fn remaining_units(&self) -> u64 {
        self.first.remaining_units() + self.second.remaining_units()
    }
}

// ------------------------------------------------------------------ spread

/// A sample of a statistic over seeds or batches: its mean, quartiles and extremes, and
/// every value in order. Serialized camelCase; every number NaN for an empty sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct Spread {
    /// The arithmetic mean (summed in order).
    pub mean: f64,
    /// The smallest value.
    pub min: f64,
    /// The first quartile: the order statistic at (n − 1)/4, interpolated linearly.
    pub q1: f64,
    /// The median ([`crate::stats::median`]).
    pub median: f64,
    /// The third quartile: the order statistic at 3(n − 1)/4, interpolated linearly.
    pub q3: f64,
    /// The largest value.
    pub max: f64,
    /// Every value, in seed (or batch) order.
    pub values: Vec<f64>,
}

impl Spread {
    /// The spread of `values` (NaN sorts last, as in [`crate::stats::median`]).
    pub fn of(values: Vec<f64>) -> Spread {
        let mut sorted = values.clone();
        sorted.sort_by(f64::total_cmp);
        let at = |p: f64| -> f64 {
            if sorted.is_empty() {
                return f64::NAN;
            }
            let x = p * (sorted.len() - 1) as f64;
            let i = x as usize;
            let f = x - i as f64;
            match sorted.get(i + 1) {
                Some(&next) if f > 0.0 => sorted[i] + f * (next - sorted[i]),
                _ => sorted[i],
            }
        };
        Spread {
            mean: mean(&values),
            min: sorted.first().copied().unwrap_or(f64::NAN),
            q1: at(0.25),
            median: median(&values),
            q3: at(0.75),
            max: sorted.last().copied().unwrap_or(f64::NAN),
            values,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_quartiles_interpolate_between_order_statistics() {
        let s = Spread::of(vec![4.0, 1.0, 3.0, 2.0, 5.0]);
        assert_eq!((s.min, s.q1, s.median, s.q3, s.max, s.mean), (1.0, 2.0, 3.0, 4.0, 5.0, 3.0));
        assert_eq!(s.values, [4.0, 1.0, 3.0, 2.0, 5.0], "values keep their order");
        let s = Spread::of(vec![0.0, 10.0]);
        assert_eq!((s.q1, s.median, s.q3), (2.5, 5.0, 7.5));
        let one = Spread::of(vec![7.0]);
        assert_eq!((one.min, one.q1, one.q3, one.max), (7.0, 7.0, 7.0, 7.0));
        assert!(Spread::of(Vec::new()).q1.is_nan());
    }

    /// Counts down from `n` units, at most `cap` per call.
    #[derive(Debug, Clone)]
    struct Countdown {
        n: u64,
        cap: usize,
    }
    impl Cell for Countdown {
        fn run(&mut self, budget: usize) -> usize {
            let k = (budget.min(self.cap) as u64).min(self.n);
            self.n -= k;
            k as usize
        }
        fn remaining(&self) -> u64 {
            self.n
        }
    }
    #[derive(Debug, Clone)]
    struct Cells {
        sizes: Vec<u64>,
        next: usize,
        taken: Vec<u64>,
    }
    impl Plan for Cells {
        type Cell = Countdown;
        fn next_cell(&mut self) -> Result<Option<Countdown>, SlamError> {
            let c = self.sizes.get(self.next).map(|&n| Countdown { n, cap: 3 });
            self.next += 1;
            Ok(c)
        }
        fn take(&mut self, _: Countdown) {
            self.taken.push(self.sizes[self.taken.len()]);
        }
        fn remaining_units(&self) -> u64 {
            self.sizes.iter().skip(self.next).sum()
        }
    }

    #[test]
    fn the_stepper_hands_every_cell_back_and_reaches_progress_one_exactly_at_the_end() {
        let plan = Cells { sizes: vec![5, 0, 7], next: 0, taken: Vec::new() };
        let mut s = Stepper::new(plan);
        let mut last = 0.0;
        let mut calls = 0;
        while !s.is_done() {
            let p = s.advance(2).unwrap();
            assert!(p >= last && (p < 1.0 || s.is_done()), "{p} after {last}");
            last = p;
            calls += 1;
            assert!(calls < 100);
        }
        assert_eq!(last, 1.0);
        assert_eq!(s.units_done(), 12);
        assert_eq!(s.plan.taken, [5, 0, 7], "the empty cell is handed back too");
        assert_eq!(s.advance(10).unwrap(), 1.0, "a finished stepper stays finished");
    }
}
