//! Long lab computations in small chunks, and split across workers: the seed pools,
//! sweeps and figures are each a *plan* of *cells* — one simulated run each (a loop lab, a
//! NEES lab of M runs, a poisoned web) — that a [`Stepper`] advances by a budget of work
//! units, so that a page's worker can call it in a loop and post the progress.
//!
//! A work unit is about one frame of a small map: a loop lab's frame, one run-step of a
//! NEES lab, and a poisoned web's frame weighted by its map, `1 + (3 + 2N)² / 4096` for N
//! landmarks ([`web_frame_units`]: a web full of clutter pays Θ(N²) per update), so a
//! budget buys roughly even time across the cells. A caller that wants chunks of even
//! duration still adapts the budget to the time the last chunk took. The labs are
//! bit-identical however their frames are chunked, so a runner advanced by any sequence
//! of budgets ends with the bits of one run straight through, natively and in wasm.
//!
//! **Shares.** Every cell a plan may ever run has an index, `0..cells()`, and depends on
//! the plan's config and its index alone, so any subset of them can be run anywhere: a
//! [`ShareRunner`] runs a [`Share`] (shard k of K, or a list of indices) and hands back a
//! [`ShareResult`], each cell's [`Cell::Output`] with its index. A [`Merger`] takes share
//! results in any order and feeds the outputs to a fresh plan *in the plan's own order*
//! ([`Plan::next_index`]), so the plan computes its result from the same values, summed
//! and sorted in the same order, as a [`Stepper`] running every cell itself: the merged
//! result is bit-identical to the one-worker run. A plan that decides as it goes (a sweep
//! that stops early, a batch that is skipped once it stayed out) decides the same way in
//! the merge, and the outputs of cells it does not need are dropped.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::labs::{LoopLab, PoisonedWeb};
use crate::stats::{mean, median};
use crate::SlamError;

/// One simulated run, done in chunks.
pub(crate) trait Cell: core::fmt::Debug + Clone {
    /// What the finished run gives: all a plan records of it.
    type Output: core::fmt::Debug + Clone + PartialEq;
    /// Does about `budget` work units and returns how many it did: more than 0 while
    /// units remain and `budget > 0`, at most `budget` plus one frame's units. `clock`
    /// (ms) is for a cell that times something (F6); the others ignore it.
    fn run(&mut self, budget: usize, clock: &mut dyn FnMut() -> f64) -> usize;
    /// Work units left.
    fn remaining(&self) -> u64;
    /// What the run gives, once `remaining()` is 0.
    fn output(&self) -> Self::Output;
}

/// One unfinished cell's turn in a chunk: runs it on what is `left` of the chunk's budget,
/// takes what it used from `left` and returns it; `None` when the chunk must end here (no
/// budget left, or a cell that did nothing with budget left, which would loop forever).
fn run_turn<C: Cell>(cell: &mut C, left: &mut usize, clock: &mut dyn FnMut() -> f64) -> Option<u64> {
    if *left == 0 {
        return None;
    }
    let used = cell.run(*left, clock);
    *left -= used.min(*left);
    (used > 0).then_some(used as u64)
}

/// The output of a plan's cells.
pub(crate) type Output<P> = <<P as Plan>::Cell as Cell>::Output;

/// A computation as a sequence of cells, each chosen when the previous one is finished
/// (so a sweep can stop early). Its candidate cells are numbered `0..cells()`; which of
/// them it runs, and in which order, it decides from the outputs it has taken.
pub(crate) trait Plan {
    /// The kind of cell the plan runs.
    type Cell: Cell;
    /// How many candidate cells the plan has (the figure table learns F7's once F4 is
    /// done; every other plan knows them all from its config).
    fn cells(&self) -> usize;
    /// Builds candidate cell `index` (< [`Plan::cells`]) from the config alone.
    ///
    /// # Errors
    /// Returns the lab's [`SlamError`] if a cell cannot be built (plans validate their
    /// setup up front, so this does not happen for a plan that was built).
    fn cell(&self, index: usize) -> Result<Self::Cell, SlamError>;
    /// An estimate of cell `index`'s work units.
    fn cell_units(&self, index: usize) -> u64;
    /// The cell the plan needs next, given what it has taken; `None` once it is complete.
    /// Asking twice without a [`Plan::take`] between gives the same index.
    fn next_index(&self) -> Option<usize>;
    /// Records what the cell of index `index` gave; `index` is [`Plan::next_index`]'s.
    fn take(&mut self, index: usize, output: Output<Self>);
    /// An estimate of the work units of the cells not taken yet (an early stop may make
    /// it too large; a plan that decides as it goes may look only one step ahead).
    fn remaining_units(&self) -> u64;
    /// The candidate cells not taken yet that the plan may still need, in the order a
    /// pool of workers should start them: cells that are needed together (a point of a
    /// sweep) slowest first, and the cells of a decision the plan has not made yet (a
    /// sweep's next point, where it may stop) after the ones before it.
    fn wanted(&self) -> Vec<usize>;
    /// The cells of [`Plan::wanted`] the plan needs whatever the outputs still to come (the
    /// rest of the point under way), in the same order. A pool hands these out first and
    /// the others only to a worker that would wait otherwise: a cell past a point where
    /// the plan may stop is work the run may throw away. By default every wanted cell (a
    /// plan that never stops early).
    fn needed(&self) -> Vec<usize> {
        self.wanted()
    }
    /// Whether `output` can be what cell `index` gives (the same loop length, seed and run
    /// count where the output names them): a share result computed for another setup is
    /// refused rather than merged.
    fn fits(&self, _index: usize, _output: &Output<Self>) -> bool {
        true
    }
}

/// Candidates `from..to` in hand-out order: slowest first (ties in index order).
pub(crate) fn slowest_first<P: Plan + ?Sized>(plan: &P, cells: impl IntoIterator<Item = usize>) -> Vec<usize> {
    let mut v: Vec<(u64, usize)> = cells.into_iter().map(|i| (plan.cell_units(i), i)).collect();
    v.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    v.into_iter().map(|(_, i)| i).collect()
}

/// Runs a [`Plan`] in chunks and tracks its progress.
#[derive(Debug, Clone)]
pub(crate) struct Stepper<P: Plan> {
    /// The plan, with the results of every cell taken so far.
    pub plan: P,
    cell: Option<(usize, P::Cell)>,
    done: bool,
    units_done: u64,
    progress: f64,
    /// The units done when the progress last moved.
    progress_units: u64,
}

impl<P: Plan> Stepper<P> {
    /// A stepper that has run nothing yet.
    pub fn new(plan: P) -> Self {
        Stepper { plan, cell: None, done: false, units_done: 0, progress: 0.0, progress_units: 0 }
    }

    /// Does about `budget` work units (a poisoned web's last frame may overshoot it;
    /// `budget = 0` only hands finished cells to the plan) and returns the progress in [0,
    /// 1]: 1 exactly when the plan is complete. `clock` (ms) is handed to the cells.
    ///
    /// # Errors
    /// Returns the plan's [`SlamError`] if a cell cannot be built.
    pub fn advance_timed(&mut self, budget: usize, clock: &mut dyn FnMut() -> f64) -> Result<f64, SlamError> {
        let mut left = budget;
        while !self.done {
            if self.cell.is_none() {
                match self.plan.next_index() {
                    Some(i) => self.cell = Some((i, self.plan.cell(i)?)),
                    None => {
                        self.done = true;
                        break;
                    }
                }
            }
            let Some((_, cell)) = self.cell.as_mut() else { break };
            if cell.remaining() > 0 {
                let Some(used) = run_turn(cell, &mut left, clock) else { break };
                self.units_done += used;
            }
            if cell.remaining() == 0 {
                if let Some((i, c)) = self.cell.take() {
                    self.plan.take(i, c.output());
                }
            }
        }
        self.update_progress();
        Ok(self.progress)
    }

    /// [`Stepper::advance_timed`] for a plan whose cells time nothing.
    ///
    /// # Errors
    /// As [`Stepper::advance_timed`].
    pub fn advance(&mut self, budget: usize) -> Result<f64, SlamError> {
        self.advance_timed(budget, &mut || 0.0)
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
            self.cell.as_ref().map_or(0, |(_, c)| c.remaining()) + self.plan.remaining_units()
        }
    }

    fn update_progress(&mut self) {
        if self.done {
            self.progress = 1.0;
            return;
        }
        let left = self.remaining_units();
        self.progress = moved_on(self.progress, &mut self.progress_units, self.units_done, left);
    }
}

// ------------------------------------------------------------------ shares

/// Which of a computation's candidate cells one worker runs.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub enum Share {
    /// Shard `k` of `of` (k from 0): the candidates `k, k + of, k + 2·of, …`. For a
    /// computation that decides as it goes this holds cells the one-worker run may never
    /// need; their outputs are dropped by the merge.
    Shard {
        /// This shard, in `0..of`.
        k: usize,
        /// The number of shards, at least 1.
        of: usize,
    },
    /// These candidates, run in this order, each once.
    Cells(Vec<usize>),
}

impl Share {
    /// The candidate indices of this share among `cells` candidates, in the order they
    /// are run.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] (field `share`) for a shard count of 0, `k ≥ of`, an
    /// index of no candidate, or an index listed twice.
    pub fn indices(&self, cells: usize) -> Result<Vec<usize>, SlamError> {
        let bad = |reason: String| SlamError::InvalidConfig { field: "share", reason };
        match self {
            Share::Shard { k, of } => {
                if *of == 0 || k >= of {
                    return Err(bad(format!("shard {k} of {of}: needs 0 ≤ k < of")));
                }
                Ok((*k..cells).step_by(*of).collect())
            }
            Share::Cells(list) => {
                let mut seen = vec![false; cells];
                for &i in list {
                    match seen.get_mut(i) {
                        None => return Err(bad(format!("cell {i} is not one of the {cells} cells (0..{cells})"))),
                        Some(true) => return Err(bad(format!("cell {i} is listed twice"))),
                        Some(s) => *s = true,
                    }
                }
                Ok(list.clone())
            }
        }
    }
}

/// One cell's output in a [`ShareResult`]. Serialized camelCase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct CellResult<O> {
    /// The cell's index among the computation's candidates.
    pub index: usize,
    /// The work units it took.
    pub units: u64,
    /// What it gave.
    pub output: O,
}

/// What a share of a computation's cells gave: to be merged, with the other shares', by
/// the computation's merge. Serialized camelCase; a page passes it from the worker that
/// ran it to the merge as it is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct ShareResult<O> {
    /// The computation ("seedPool", "gateSweep", …).
    pub runner: String,
    /// A hash of its config (16 hex digits): a merge refuses the cells of another config.
    pub fingerprint: String,
    /// Every cell of the share finished, in the order they were run.
    pub cells: Vec<CellResult<O>>,
}

/// FNV-1a (64-bit) of a config's `Debug` text, as 16 hex digits: the same config gives the
/// same text natively and in wasm (floats print their shortest round-trip form).
pub(crate) fn fingerprint(config: &impl core::fmt::Debug) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in format!("{config:?}").bytes() {
        h ^= byte as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Runs a [`Share`] of a plan's candidate cells in chunks.
#[derive(Debug, Clone)]
pub(crate) struct ShareRunner<P: Plan> {
    /// The plan, which builds the cells (it takes nothing).
    pub plan: P,
    runner: &'static str,
    fingerprint: String,
    indices: Vec<usize>,
    next: usize,
    cell: Option<(usize, P::Cell, u64)>,
    done: Vec<CellResult<Output<P>>>,
    units_done: u64,
    progress: f64,
}

impl<P: Plan> ShareRunner<P> {
    /// The cells of `share` among `plan`'s candidates, nothing run yet.
    ///
    /// # Errors
    /// As [`Share::indices`].
    pub fn new(plan: P, runner: &'static str, fingerprint: String, share: &Share) -> Result<Self, SlamError> {
        let indices = share.indices(plan.cells())?;
        Ok(ShareRunner {
            plan,
            runner,
            fingerprint,
            indices,
            next: 0,
            cell: None,
            done: Vec::new(),
            units_done: 0,
            progress: 0.0,
        })
    }

    /// Does about `budget` work units and returns the progress of the share in [0, 1],
    /// 1 exactly when every cell of it is done. `clock` (ms) is handed to the cells.
    ///
    /// # Errors
    /// Returns the plan's [`SlamError`] if a cell cannot be built.
    pub fn advance(&mut self, budget: usize, clock: &mut dyn FnMut() -> f64) -> Result<f64, SlamError> {
        let mut left = budget;
        loop {
            if self.cell.is_none() {
                let Some(&i) = self.indices.get(self.next) else { break };
                self.cell = Some((i, self.plan.cell(i)?, 0));
                self.next += 1;
            }
            let Some((_, cell, units)) = self.cell.as_mut() else { break };
            if cell.remaining() > 0 {
                let Some(used) = run_turn(cell, &mut left, clock) else { break };
                *units += used;
                self.units_done += used;
            }
            if cell.remaining() == 0 {
                if let Some((index, c, units)) = self.cell.take() {
                    self.done.push(CellResult { index, units, output: c.output() });
                }
            }
        }
        let total: u64 = self.units_done
            + self.cell.as_ref().map_or(0, |(_, c, _)| c.remaining())
            + self.indices[self.next..].iter().map(|&i| self.plan.cell_units(i)).sum::<u64>();
        self.progress = if self.is_done() {
            1.0
        } else if total == 0 {
            self.progress
        } else {
            self.progress.max((self.units_done as f64 / total as f64).min(PROGRESS_BEFORE_END))
        };
        Ok(self.progress)
    }

    /// Every cell of the share is done.
    pub fn is_done(&self) -> bool {
        self.cell.is_none() && self.next >= self.indices.len()
    }

    /// Work units done over the estimate of all of the share's, never decreasing.
    pub fn progress(&self) -> f64 {
        self.progress
    }

    /// Work units done so far.
    pub fn units_done(&self) -> u64 {
        self.units_done
    }

    /// The share's cells, in the order they run.
    pub fn indices(&self) -> &[usize] {
        &self.indices
    }

    /// The cells finished so far, with their outputs.
    pub fn result(&self) -> ShareResult<Output<P>> {
        ShareResult { runner: self.runner.to_string(), fingerprint: self.fingerprint.clone(), cells: self.done.clone() }
    }
}

/// Merges share results into a plan: every output is handed to the plan in the plan's own
/// order, as soon as the outputs before it are in, so the plan's result is the one-worker
/// run's, bit for bit, whatever shares the cells came in and in whatever order.
#[derive(Debug, Clone)]
pub(crate) struct Merger<P: Plan> {
    /// The plan, with every output taken so far.
    pub plan: P,
    runner: &'static str,
    fingerprint: String,
    /// Outputs in, not taken yet (the plan waits for a cell before them).
    received: BTreeMap<usize, CellResult<Output<P>>>,
    /// The outputs the plan has taken (kept to check a cell that comes again).
    taken: BTreeMap<usize, CellResult<Output<P>>>,
    /// Cells under way in a worker, with the units done there so far.
    running: BTreeMap<usize, u64>,
    progress: f64,
    /// The units in (taken, received, under way) when the progress last moved.
    progress_units: u64,
}

impl<P: Plan> Merger<P> {
    /// A merge that has taken nothing yet.
    pub fn new(plan: P, runner: &'static str, fingerprint: String) -> Self {
        Merger {
            plan,
            runner,
            fingerprint,
            received: BTreeMap::new(),
            taken: BTreeMap::new(),
            running: BTreeMap::new(),
            progress: 0.0,
            progress_units: 0,
        }
    }

    /// Takes a share result's outputs and hands the plan every output it can take now.
    /// A cell already in (from another share) must have given the same output.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] (field `partial`), leaving the merge as it was, for a
    /// result of another computation or config, an index of no candidate (F7's cells are
    /// candidates once F4 is merged), or an output that cannot be the cell's or differs
    /// from the one already in.
    pub fn add(&mut self, share: &ShareResult<Output<P>>) -> Result<(), SlamError> {
        let bad = |reason: String| SlamError::InvalidConfig { field: "partial", reason };
        if share.runner != self.runner {
            return Err(bad(format!("a {} result cannot be merged into a {}", share.runner, self.runner)));
        }
        if share.fingerprint != self.fingerprint {
            return Err(bad(format!(
                "computed for another {} config (fingerprint {}, this one's {})",
                self.runner, share.fingerprint, self.fingerprint
            )));
        }
        let cells = self.plan.cells();
        let mut fresh = BTreeMap::new();
        for c in &share.cells {
            if c.index >= cells {
                return Err(bad(format!("cell {} is not one of the {cells} cells known", c.index)));
            }
            if !self.plan.fits(c.index, &c.output) {
                return Err(bad(format!("cell {}'s output is not what that cell gives in this config", c.index)));
            }
            let known = self.received.get(&c.index).or(self.taken.get(&c.index)).or(fresh.get(&c.index));
            match known {
                Some(k) if k.output != c.output => {
                    return Err(bad(format!("cell {} is in two results with different outputs", c.index)))
                }
                Some(_) => {}
                None => {
                    fresh.insert(c.index, c.clone());
                }
            }
        }
        for (i, c) in fresh {
            self.running.remove(&i);
            self.received.insert(i, c);
        }
        self.feed();
        Ok(())
    }

    /// Hands the plan the outputs it waits for, in its order.
    fn feed(&mut self) {
        while let Some(i) = self.plan.next_index() {
            let Some(c) = self.received.remove(&i) else { break };
            self.plan.take(i, c.output.clone());
            self.taken.insert(i, c);
        }
        if self.is_done() {
            // Outputs of cells the plan did not need.
            self.received.clear();
            self.running.clear();
        }
        self.update_progress();
    }

    /// The plan is complete: every cell it needs has been taken.
    pub fn is_done(&self) -> bool {
        self.plan.next_index().is_none()
    }

    /// The cells the plan may still need that no result has brought yet, in the order a
    /// pool should start them (see [`Plan::wanted`]).
    pub fn wanted(&self) -> Vec<usize> {
        if self.is_done() {
            return Vec::new();
        }
        self.plan.wanted().into_iter().filter(|i| !self.received.contains_key(i)).collect()
    }

    /// The cells of [`Merger::wanted`] the plan needs whatever the outputs still to come
    /// (see [`Plan::needed`]), in the same order.
    pub fn needed(&self) -> Vec<usize> {
        if self.is_done() {
            return Vec::new();
        }
        self.plan.needed().into_iter().filter(|i| !self.received.contains_key(i)).collect()
    }

    /// The first cell the plan waits for, if it waits.
    pub fn waiting_for(&self) -> Option<usize> {
        self.plan.next_index()
    }

    /// Records that cell `index` is under way in a worker with `units` done there (for
    /// the progress); `units = None` when the worker gave it up.
    pub fn set_running(&mut self, index: usize, units: Option<u64>) {
        match units {
            Some(u) if !self.received.contains_key(&index) && !self.taken.contains_key(&index) => {
                self.running.insert(index, u);
            }
            _ => {
                self.running.remove(&index);
            }
        }
        self.update_progress();
    }

    /// Work units in (taken, waiting to be taken, and under way) over those and the
    /// estimate of the rest; never decreasing, below 1 until the merge is complete.
    pub fn progress(&self) -> f64 {
        self.progress
    }

    fn update_progress(&mut self) {
        if self.is_done() {
            self.progress = 1.0;
            return;
        }
        let taken: u64 = self.taken.values().map(|c| c.units).sum();
        let received: u64 = self.received.values().map(|c| c.units).sum();
        let running: u64 = self.running.values().sum();
        // The plan's estimate counts every cell it has not taken: less the estimates of
        // those already in or under way.
        let counted: u64 = self
            .received
            .keys()
            .map(|&i| self.plan.cell_units(i))
            .chain(self.running.iter().map(|(&i, &u)| u.min(self.plan.cell_units(i))))
            .sum();
        let left = self.plan.remaining_units().saturating_sub(counted);
        self.progress = moved_on(self.progress, &mut self.progress_units, taken + received + running, left);
    }

    /// Merges `shares` into a fresh plan and checks that it is complete.
    ///
    /// # Errors
    /// As [`Merger::add`], and [`SlamError::InvalidConfig`] (field `partial`) naming the
    /// first cell the plan needs that no share holds.
    pub fn merge_all(mut self, shares: &[ShareResult<Output<P>>]) -> Result<P, SlamError> {
        for s in shares {
            self.add(s)?;
        }
        match self.plan.next_index() {
            None => Ok(self.plan),
            Some(i) => Err(SlamError::InvalidConfig {
                field: "partial",
                reason: format!("cell {i} is needed and in none of the {} results", shares.len()),
            }),
        }
    }
}

/// The public face of a chunked computation: a struct wrapping a [`Stepper`] over
/// `$plan`, with `new` (validating through `$plan::new`), `advance`, `is_done`,
/// `progress`, `config` and `result` (reading the plan's `config` field and `result()`)
/// and `run` (all of it at once); and its shares: `cells` (the candidates), `share` (a
/// `$share` runner over a [`Share`] of them, handing back a `$partial`) and `merge` (the
/// one function that turns partials into the one-worker result), with `$merge`, the same
/// merge taking partials as they come. `advance:` documents what a work unit is there,
/// `result:` what the result holds before the end; the caller's doc comments go on the
/// struct.
macro_rules! chunked_runner {
    (
        $(#[$meta:meta])*
        pub struct $runner:ident(Stepper<$plan:ident>);
        config: $config:ident, result: $result:ident;
        share: $share:ident, merge: $merge:ident, partial: $partial:ident = $output:ty, name: $name:literal;
        advance: $advance:literal;
        progress: $progress:literal;
        result: $result_doc:literal;
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone)]
        pub struct $runner {
            stepper: $crate::labs::chunked::Stepper<$plan>,
        }

        #[doc = concat!("What a share of a [`", stringify!($runner), "`]'s cells gives, for [`", stringify!($runner), "::merge`].")]
        pub type $partial = $crate::labs::chunked::ShareResult<$output>;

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
            /// How many candidate cells the computation has: the indices a [`Share`](crate::labs::Share) picks from.
            ///
            /// # Errors
            #[doc = concat!("As [`", stringify!($runner), "::new`].")]
            pub fn cells(config: $config) -> Result<usize, $crate::SlamError> {
                use $crate::labs::chunked::Plan as _;
                Ok($plan::new(config)?.cells())
            }
            /// A runner of `share`'s cells alone, for one of several workers; its partial
            #[doc = concat!("result goes to [`", stringify!($runner), "::merge`] (or a [`", stringify!($merge), "`]).")]
            ///
            /// # Errors
            #[doc = concat!("As [`", stringify!($runner), "::new`], and [`SlamError::InvalidConfig`](crate::SlamError::InvalidConfig) as [`Share::indices`](crate::labs::Share::indices) gives it.")]
            pub fn share(config: $config, share: &$crate::labs::Share) -> Result<$share, $crate::SlamError> {
                let fingerprint = $crate::labs::chunked::fingerprint(&config);
                let plan = $plan::new(config)?;
                Ok($share { inner: $crate::labs::chunked::ShareRunner::new(plan, $name, fingerprint, share)? })
            }
            /// The partial results of shares merged in cell order: the result of the
            /// one-worker run, bit for bit, whichever shares the cells came in (the cells a
            /// share ran that the run does not need are dropped).
            ///
            /// # Errors
            #[doc = concat!("As [`", stringify!($runner), "::new`]; as [`", stringify!($merge), "::add`]; and [`SlamError::InvalidConfig`](crate::SlamError::InvalidConfig) (field `partial`) naming the first cell needed that no partial holds.")]
            pub fn merge(config: $config, partials: &[$partial]) -> Result<$result, $crate::SlamError> {
                Ok($merge::new(config)?.inner.merge_all(partials)?.result())
            }
        }

        #[doc = concat!("A share of a [`", stringify!($runner), "`]'s cells, run in chunks ([`", stringify!($runner), "::share`]).")]
        #[derive(Debug, Clone)]
        pub struct $share {
            inner: $crate::labs::chunked::ShareRunner<$plan>,
        }

        impl $share {
            #[doc = $advance]
            ///
            /// Returns the progress of the share in [0, 1], 1 exactly when every cell of
            /// it is done. Cannot fail for a share that was built.
            pub fn advance(&mut self, budget: usize) -> Result<f64, $crate::SlamError> {
                self.inner.advance(budget, &mut || 0.0)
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
            pub fn result(&self) -> $partial {
                self.inner.result()
            }
        }

        #[doc = concat!("A [`", stringify!($runner), "`] merged from partial results as they come: each taken in cell order as soon as the cells before it are in, so [`", stringify!($merge), "::result`] grows as the one-worker run's would, and ends as its bits.")]
        #[derive(Debug, Clone)]
        pub struct $merge {
            inner: $crate::labs::chunked::Merger<$plan>,
        }

        impl $merge {
            /// A merge that has taken nothing yet.
            ///
            /// # Errors
            #[doc = concat!("As [`", stringify!($runner), "::new`].")]
            pub fn new(config: $config) -> Result<Self, $crate::SlamError> {
                let fingerprint = $crate::labs::chunked::fingerprint(&config);
                Ok($merge { inner: $crate::labs::chunked::Merger::new($plan::new(config)?, $name, fingerprint) })
            }
            /// Takes a partial result (a share's, in full or so far) and every output the
            /// computation can take now, in cell order.
            ///
            /// # Errors
            /// [`SlamError::InvalidConfig`](crate::SlamError::InvalidConfig) (field
            /// `partial`), leaving the merge as it was: a partial of another computation or
            /// config, an index of no cell, or a cell's output that cannot be its own or
            /// differs from the one already in.
            pub fn add(&mut self, partial: &$partial) -> Result<(), $crate::SlamError> {
                self.inner.add(partial)
            }
            /// Every cell the computation needs is in.
            pub fn is_done(&self) -> bool {
                self.inner.is_done()
            }
            #[doc = $result_doc]
            pub fn result(&self) -> $result {
                self.inner.plan.result()
            }
            /// The cells the computation may still need that no partial has brought, in
            /// the order a pool of workers should start them (slowest first among the
            /// cells needed together, a point the computation may stop before after the
            /// points before it).
            pub fn wanted(&self) -> Vec<usize> {
                self.inner.wanted()
            }
            /// The cells of `wanted` the computation needs whatever the outputs still to
            /// come (the rest of the point under way), in the same order: a pool hands
            /// these out first.
            pub fn needed(&self) -> Vec<usize> {
                self.inner.needed()
            }
            /// The first cell the computation waits for; `None` once it is done.
            pub fn waiting_for(&self) -> Option<usize> {
                self.inner.waiting_for()
            }
            /// How many candidate cells there are.
            pub fn cells(&self) -> usize {
                use $crate::labs::chunked::Plan as _;
                self.inner.plan.cells()
            }
            /// Records that cell `index` is under way in a worker with `units` work units
            /// done there (`None`: no longer), for [`Self::progress`].
            pub fn set_running(&mut self, index: usize, units: Option<u64>) {
                self.inner.set_running(index, units)
            }
            /// Work units in (and under way) over those and the estimate of the rest, in
            /// [0, 1], never decreasing, 1 exactly when the computation is done.
            pub fn progress(&self) -> f64 {
                self.inner.progress()
            }
            /// The setup.
            pub fn config(&self) -> &$config {
                &self.inner.plan.config
            }
        }
    };
}
pub(crate) use chunked_runner;

/// The most progress a computation reports before it is complete.
pub(crate) const PROGRESS_BEFORE_END: f64 = 0.999;

/// The progress `p` moved on by the work done since it last moved (`units` now, `*last`
/// then, which it updates) with `left` units estimated to remain: that work's share of
/// itself and what remains moves `p` that share of the way to 1. With estimates that
/// hold, this is the units done over the total; when an estimate grows (a sweep that
/// goes on, runs that cost more than the last), the progress slows instead of standing
/// still until the work catches up with the old figure. Never backwards, never 1 before
/// the end.
pub(crate) fn moved_on(p: f64, last: &mut u64, units: u64, left: u64) -> f64 {
    if units <= *last {
        return p;
    }
    let delta = (units - *last) as f64;
    *last = units;
    (p + (1.0 - p) * delta / (delta + left as f64)).clamp(p, PROGRESS_BEFORE_END.max(p))
}

// ------------------------------------------------------------------ cells

/// A loop lab's run at one mark: its frame count, claimed map σ and map RMSE. Serialized
/// camelCase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct LoopMark {
    /// Frames driven.
    pub step: usize,
    /// The claimed map σ (m).
    pub claimed_map_sigma_m: f64,
    /// The map RMSE (m).
    pub map_rmse_m: f64,
}

/// One landmark's marginal σ per coordinate at the end of a loop lab's run. Serialized
/// camelCase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct LandmarkSigma {
    /// The landmark's id (its beacon's index).
    pub id: u32,
    /// √Σ(mₓ, mₓ) (m).
    pub sigma_x_m: f64,
    /// √Σ(mᵧ, mᵧ) (m).
    pub sigma_y_m: f64,
}

/// What a loop lab's run gives: its marks, and (where asked for) every landmark's σ at its
/// end. Serialized camelCase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct LoopRun {
    /// One entry per mark reached, in order.
    pub marks: Vec<LoopMark>,
    /// Per landmark in the map's order, its σ at the end; empty unless asked for.
    pub landmarks: Vec<LandmarkSigma>,
}

/// A loop lab driven for `frames` frames, with its claim and error taken at each of
/// `marks` (frame counts in 1..=`frames`; others are dropped).
#[derive(Debug, Clone)]
pub(crate) struct LoopCell {
    /// The lab, after the frames done so far.
    pub lab: LoopLab,
    frames: usize,
    marks: Vec<usize>,
    sigmas: bool,
    /// One entry per mark reached, in order.
    taken: Vec<LoopMark>,
    done: usize,
}

impl LoopCell {
    /// `lab` at its start, to be driven `frames` frames, marked at `marks`; with `sigmas`
    /// its output holds every landmark's σ at the end.
    pub fn new(lab: LoopLab, frames: usize, mut marks: Vec<usize>, sigmas: bool) -> Self {
        marks.retain(|&m| m > 0 && m <= frames);
        marks.sort_unstable();
        marks.dedup();
        LoopCell { lab, frames, marks, sigmas, taken: Vec::new(), done: 0 }
    }
}

impl Cell for LoopCell {
    type Output = LoopRun;
    fn run(&mut self, budget: usize, _: &mut dyn FnMut() -> f64) -> usize {
        let next_mark = self.marks.get(self.taken.len()).copied().unwrap_or(self.frames);
        let k = budget.min(next_mark - self.done);
        if k > 0 {
            self.lab.step(k);
            self.done += k;
        }
        if self.marks.get(self.taken.len()) == Some(&self.done) {
            let s = self.lab.snapshot();
            self.taken.push(LoopMark {
                step: s.step,
                claimed_map_sigma_m: s.claimed_map_sigma_m,
                map_rmse_m: s.map_rmse_m,
            });
        }
        k
    }
    fn remaining(&self) -> u64 {
        (self.frames - self.done) as u64
    }
    fn output(&self) -> LoopRun {
        let landmarks = if self.sigmas {
            let f = self.lab.filter();
            f.landmark_ids()
                .into_iter()
                .enumerate()
                .map(|(j, id)| {
                    let l = crate::filter::landmark_index(j);
                    LandmarkSigma {
                        id,
                        sigma_x_m: f.covariance_entry(l, l).unwrap_or(f64::NAN).sqrt(),
                        sigma_y_m: f.covariance_entry(l + 1, l + 1).unwrap_or(f64::NAN).sqrt(),
                    }
                })
                .collect()
        } else {
            Vec::new()
        };
        LoopRun { marks: self.taken.clone(), landmarks }
    }
}

/// What a poisoned web's run gives: its counts after the last frame, JCBB's search work,
/// and the work units it took. Serialized camelCase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct WebRun {
    /// Live duplicates after the last frame.
    pub duplicates: usize,
    /// Wrong associations over the run.
    pub wrong_associations: usize,
    /// Live false landmarks after the last frame.
    pub false_landmarks: usize,
    /// Beacons detected but unmapped after the last frame.
    pub unmapped_beacons: usize,
    /// Live landmarks after the last frame.
    pub landmarks: usize,
    /// JCBB's search work over the run (zero under individual association).
    pub search: crate::filter::JcbbStats,
    /// Work units the run took (its frames, each weighted by the size of the map then).
    pub units: u64,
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
    type Output = WebRun;
    fn run(&mut self, budget: usize, _: &mut dyn FnMut() -> f64) -> usize {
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
    fn output(&self) -> WebRun {
        let s = self.web.snapshot();
        WebRun {
            duplicates: s.duplicates,
            wrong_associations: s.wrong_associations,
            false_landmarks: s.false_landmarks,
            unmapped_beacons: s.unmapped_beacons,
            landmarks: s.landmark_count,
            search: self.web.filter().jcbb_stats(),
            units: self.units,
        }
    }
}

/// Two plans of the same kind of cell, one after the other: the second's candidates are
/// numbered after the first's.
#[derive(Debug, Clone)]
pub(crate) struct Chain<A, B> {
    /// The plan run first.
    pub first: A,
    /// The plan run once the first is complete.
    pub second: B,
}

impl<A, B> Chain<A, B> {
    /// `first`, then `second`.
    pub fn new(first: A, second: B) -> Self {
        Chain { first, second }
    }
}

impl<A: Plan, B: Plan<Cell = A::Cell>> Plan for Chain<A, B> {
    type Cell = A::Cell;
    fn cells(&self) -> usize {
        self.first.cells() + self.second.cells()
    }
    fn cell(&self, index: usize) -> Result<A::Cell, SlamError> {
        match index.checked_sub(self.first.cells()) {
            None => self.first.cell(index),
            Some(i) => self.second.cell(i),
        }
    }
    fn cell_units(&self, index: usize) -> u64 {
        match index.checked_sub(self.first.cells()) {
            None => self.first.cell_units(index),
            Some(i) => self.second.cell_units(i),
        }
    }
    fn next_index(&self) -> Option<usize> {
        match self.first.next_index() {
            Some(i) => Some(i),
            None => self.second.next_index().map(|i| i + self.first.cells()),
        }
    }
    fn take(&mut self, index: usize, output: Output<Self>) {
        match index.checked_sub(self.first.cells()) {
            None => self.first.take(index, output),
            Some(i) => self.second.take(i, output),
        }
    }
    fn remaining_units(&self) -> u64 {
        self.first.remaining_units() + self.second.remaining_units()
    }
    fn wanted(&self) -> Vec<usize> {
        let n = self.first.cells();
        let mut v = self.first.wanted();
        v.extend(self.second.wanted().into_iter().map(|i| i + n));
        v
    }
    fn needed(&self) -> Vec<usize> {
        let n = self.first.cells();
        let mut v = self.first.needed();
        v.extend(self.second.needed().into_iter().map(|i| i + n));
        v
    }
    fn fits(&self, index: usize, output: &Output<Self>) -> bool {
        match index.checked_sub(self.first.cells()) {
            None => self.first.fits(index, output),
            Some(i) => self.second.fits(i, output),
        }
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

    /// Counts down from `n` units, at most `cap` per call; gives `10 n`.
    #[derive(Debug, Clone)]
    struct Countdown {
        start: u64,
        n: u64,
        cap: usize,
    }
    impl Cell for Countdown {
        type Output = u64;
        fn run(&mut self, budget: usize, _: &mut dyn FnMut() -> f64) -> usize {
            let k = (budget.min(self.cap) as u64).min(self.n);
            self.n -= k;
            k as usize
        }
        fn remaining(&self) -> u64 {
            self.n
        }
        fn output(&self) -> u64 {
            10 * self.start
        }
    }
    /// Cells of the given sizes in order, stopping once the outputs taken sum to `stop`
    /// or more (a plan that decides as it goes).
    #[derive(Debug, Clone)]
    struct Cells {
        sizes: Vec<u64>,
        stop: u64,
        taken: Vec<u64>,
    }
    impl Cells {
        fn new(sizes: Vec<u64>, stop: u64) -> Self {
            Cells { sizes, stop, taken: Vec::new() }
        }
    }
    impl Plan for Cells {
        type Cell = Countdown;
        fn cells(&self) -> usize {
            self.sizes.len()
        }
        fn cell(&self, index: usize) -> Result<Countdown, SlamError> {
            Ok(Countdown { start: self.sizes[index], n: self.sizes[index], cap: 3 })
        }
        fn cell_units(&self, index: usize) -> u64 {
            self.sizes[index]
        }
        fn next_index(&self) -> Option<usize> {
            let i = self.taken.len();
            (i < self.sizes.len() && self.taken.iter().sum::<u64>() < self.stop).then_some(i)
        }
        fn take(&mut self, index: usize, output: u64) {
            assert_eq!(index, self.taken.len(), "outputs are taken in the plan's order");
            self.taken.push(output);
        }
        fn remaining_units(&self) -> u64 {
            self.sizes.iter().skip(self.taken.len()).sum()
        }
        fn wanted(&self) -> Vec<usize> {
            if self.next_index().is_none() {
                return Vec::new();
            }
            (self.taken.len()..self.sizes.len()).collect()
        }
    }

    #[test]
    fn the_stepper_hands_every_cell_back_and_reaches_progress_one_exactly_at_the_end() {
        let mut s = Stepper::new(Cells::new(vec![5, 0, 7], u64::MAX));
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
        assert_eq!(s.plan.taken, [50, 0, 70], "the empty cell is handed back too");
        assert_eq!(s.advance(10).unwrap(), 1.0, "a finished stepper stays finished");
    }

    #[test]
    fn shares_pick_every_candidate_once_and_refuse_bad_lists() {
        for of in 1..=5 {
            let mut all: Vec<usize> = (0..of).flat_map(|k| Share::Shard { k, of }.indices(11).unwrap()).collect();
            all.sort_unstable();
            assert_eq!(all, (0..11).collect::<Vec<_>>(), "{of} shards");
        }
        assert_eq!(Share::Cells(vec![4, 1]).indices(5).unwrap(), [4, 1], "a list keeps its order");
        for bad in [
            Share::Shard { k: 0, of: 0 },
            Share::Shard { k: 3, of: 3 },
            Share::Cells(vec![5]),
            Share::Cells(vec![1, 1]),
        ] {
            assert!(matches!(bad.indices(5), Err(SlamError::InvalidConfig { field: "share", .. })), "{bad:?}");
        }
    }

    fn shard(plan: &Cells, k: usize, of: usize) -> ShareResult<u64> {
        let mut r = ShareRunner::new(plan.clone(), "cells", "f".into(), &Share::Shard { k, of }).unwrap();
        while !r.is_done() {
            r.advance(4, &mut || 0.0).unwrap();
        }
        assert_eq!(r.progress(), 1.0);
        r.result()
    }

    #[test]
    fn a_merge_of_shards_in_any_order_takes_what_the_stepper_takes_and_drops_the_rest() {
        // Stops after the third cell (50 + 10 + 70 ≥ 120): the shards run all six.
        let plan = Cells::new(vec![5, 1, 7, 2, 9, 3], 120);
        let one = Stepper::new(plan.clone()).run_to_end().unwrap().taken;
        assert_eq!(one, [50, 10, 70]);
        for of in 1..=6 {
            let mut shards: Vec<_> = (0..of).map(|k| shard(&plan, k, of)).collect();
            shards.reverse();
            let mut m = Merger::new(plan.clone(), "cells", "f".into());
            let mut last = 0.0;
            for s in &shards {
                assert!(!m.is_done());
                m.add(s).unwrap();
                assert!(m.progress() >= last);
                last = m.progress();
            }
            assert!(m.is_done() && m.wanted().is_empty() && m.progress() == 1.0);
            assert_eq!(m.plan.taken, one, "{of} shards");
        }
    }

    #[test]
    fn a_merge_refuses_another_config_a_conflicting_output_and_a_missing_cell_and_changes_nothing() {
        let plan = Cells::new(vec![5, 1, 7], u64::MAX);
        let s = shard(&plan, 0, 2);
        let mut m = Merger::new(plan.clone(), "cells", "f".into());
        m.add(&s).unwrap();
        assert_eq!(m.wanted(), [1], "cells 0 and 2 are in; the plan waits for 1");
        assert_eq!(m.plan.taken, [50]);
        let other = ShareResult { fingerprint: "g".into(), ..s.clone() };
        let mut conflict = s.clone();
        conflict.cells[1].output += 1;
        let far = ShareResult { cells: vec![CellResult { index: 9, units: 1, output: 0 }], ..s.clone() };
        for bad in [other, conflict, far] {
            let before = format!("{:?}", m.plan.taken);
            assert!(matches!(m.add(&bad), Err(SlamError::InvalidConfig { field: "partial", .. })), "{bad:?}");
            assert_eq!(format!("{:?}", m.plan.taken), before);
            assert_eq!(m.wanted(), [1]);
        }
        m.add(&s).unwrap();
        let missing = Merger::new(plan.clone(), "cells", "f".into()).merge_all(std::slice::from_ref(&s));
        assert!(
            matches!(missing, Err(SlamError::InvalidConfig { field: "partial", ref reason }) if reason.contains("cell 1"))
        );
        let done =
            Merger::new(plan, "cells", "f".into()).merge_all(&[s, shard(&Cells::new(vec![5, 1, 7], u64::MAX), 1, 2)]);
        assert_eq!(done.unwrap().taken, [50, 10, 70]);
    }

    #[test]
    fn fingerprints_tell_configs_apart() {
        assert_eq!(fingerprint(&(1.0, 2)), fingerprint(&(1.0, 2)));
        assert_ne!(fingerprint(&(1.0, 2)), fingerprint(&(1.0000000000000002, 2)));
        assert_eq!(fingerprint(&0).len(), 16);
    }

    #[test]
    fn progress_moved_on_by_the_work_is_the_share_done_while_the_estimate_holds_and_slows_when_it_grows() {
        // Estimates that hold: 10 units of 40, then 10 more, then 15: the units over the total.
        let (mut p, mut last) = (0.0, 0);
        for (done, left, want) in [(10, 30, 0.25), (20, 20, 0.5), (35, 5, 0.875)] {
            p = moved_on(p, &mut last, done, left);
            assert!((p - want).abs() < 1e-12, "{done} of {} units: {p}", done + left);
        }
        // The estimate of what is left grows tenfold: the progress still moves with each
        // unit of work, never back, and stays below 1 however much is done.
        let mut q = p;
        for done in 36..200 {
            let next = moved_on(q, &mut last, done, 50);
            assert!(next > q && next < 1.0, "{q} → {next}");
            q = next;
        }
        // No work since the last move: it stays put, whatever the estimate says.
        assert_eq!(moved_on(q, &mut last, 199, 0), q);
    }
}
