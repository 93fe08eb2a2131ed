//! The NEES lab's Monte Carlo as cells: each of its M runs driven on its own to the end,
//! its NEES per step kept, and the mean per step summed over the runs in run order at the
//! end — the very sums [`NeesLab`](crate::labs::NeesLab) makes in lockstep (0, then run
//! 0's NEES, run 1's, …, over M), so a Monte Carlo split across workers by
//! [`NeesMonteCarlo::share`] and put together by [`NeesMonteCarlo::merge`] gives the NEES
//! lab's curves and summary bit for bit.

use serde::{Deserialize, Serialize};

use crate::filter::Feature;
use crate::labs::chunked::{chunked_runner, slowest_first, Cell, Plan};
use crate::labs::nees::{Bands, Run};
use crate::labs::{NeesConfig, NeesSnapshot};
use crate::SlamError;

/// One run's pose NEES, one value per step (NaN where the filter refused the frame).
/// Serialized camelCase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct NeesTrace {
    /// NEES per step, from step 1.
    pub nees: Vec<f64>,
}

/// A NEES Monte Carlo's curves and summary, as the NEES lab gives them once every run is
/// done. Serialized camelCase.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct NeesMonteCarloResult {
    /// Runs finished.
    pub runs_done: usize,
    /// The M-run mean NEES per step ([`NeesLab::mean_nees`](crate::labs::NeesLab::mean_nees));
    /// empty until every run is done.
    pub mean_nees: Vec<f64>,
    /// Run 0's NEES per step ([`NeesLab::single_run_nees`](crate::labs::NeesLab::single_run_nees));
    /// empty until every run is done.
    pub single_run_nees: Vec<f64>,
    /// The lab's summary of those curves ([`NeesLab::snapshot`](crate::labs::NeesLab::snapshot)).
    pub snapshot: NeesSnapshot,
}

/// One run of the Monte Carlo, driven to its end.
#[derive(Debug, Clone)]
pub(crate) struct TraceCell {
    run: Run,
    steps: usize,
    nees: Vec<f64>,
    features: Vec<Feature>,
}

impl Cell for TraceCell {
    type Output = NeesTrace;
    fn run(&mut self, budget: usize, _: &mut dyn FnMut() -> f64) -> usize {
        let k = budget.min(self.steps - self.nees.len());
        for _ in 0..k {
            let v = self.run.step(&mut self.features);
            self.nees.push(v);
        }
        k
    }
    fn remaining(&self) -> u64 {
        (self.steps - self.nees.len()) as u64
    }
    fn output(&self) -> NeesTrace {
        NeesTrace { nees: self.nees.clone() }
    }
}

/// The cells of a Monte Carlo: run after run (cell i is run i).
#[derive(Debug, Clone)]
pub(crate) struct NeesRunsPlan {
    config: NeesConfig,
    steps: usize,
    bands: Bands,
    traces: Vec<Vec<f64>>,
}

impl NeesRunsPlan {
    pub(crate) fn new(config: NeesConfig) -> Result<Self, SlamError> {
        config.validate()?;
        Ok(NeesRunsPlan { steps: config.steps_per_run(), bands: Bands::of(&config)?, traces: Vec::new(), config })
    }

    pub(crate) fn result(&self) -> NeesMonteCarloResult {
        let m = self.config.runs;
        let done = self.traces.len() == m;
        let (mean, single) = if done {
            // Step by step, the runs in order from 0: the NEES lab's own sums.
            let mean = (0..self.steps)
                .map(|t| {
                    let mut sum = 0.0;
                    for trace in &self.traces {
                        sum += trace[t];
                    }
                    sum / m as f64
                })
                .collect();
            (mean, self.traces[0].clone())
        } else {
            (Vec::new(), Vec::new())
        };
        let steps_done = if done { self.steps } else { 0 };
        let progress = (self.traces.len() as f64 / m as f64).min(1.0);
        NeesMonteCarloResult {
            runs_done: self.traces.len(),
            snapshot: self.bands.snapshot(steps_done, self.steps, progress, &mean, &single),
            mean_nees: mean,
            single_run_nees: single,
        }
    }
}

impl Plan for NeesRunsPlan {
    type Cell = TraceCell;
    fn cells(&self) -> usize {
        self.config.runs
    }
    fn cell(&self, index: usize) -> Result<TraceCell, SlamError> {
        Ok(TraceCell {
            run: Run::new(&self.config, index)?,
            steps: self.steps,
            nees: Vec::with_capacity(self.steps),
            features: Vec::new(),
        })
    }
    fn cell_units(&self, _: usize) -> u64 {
        self.steps as u64
    }
    fn next_index(&self) -> Option<usize> {
        (self.traces.len() < self.config.runs).then_some(self.traces.len())
    }
    fn take(&mut self, _: usize, trace: NeesTrace) {
        self.traces.push(trace.nees);
    }
    fn remaining_units(&self) -> u64 {
        ((self.config.runs - self.traces.len()) * self.steps) as u64
    }
    fn wanted(&self) -> Vec<usize> {
        slowest_first(self, self.traces.len()..self.config.runs)
    }
    fn fits(&self, _: usize, trace: &NeesTrace) -> bool {
        trace.nees.len() == self.steps
    }
}

chunked_runner! {
    /// The NEES lab's Monte Carlo run by run, for splitting across workers (see the
    /// module docs); its result is the lab's curves and summary.
    pub struct NeesMonteCarlo(Stepper<NeesRunsPlan>);
    config: NeesConfig, result: NeesMonteCarloResult;
    share: NeesMonteCarloShare, merge: NeesMonteCarloMerge, partial: NeesMonteCarloPartial = NeesTrace, name: "neesMonteCarlo";
    advance: "Does at most `budget` run-steps (one step of one run).";
    progress: "Run-steps done over run-steps in all, never decreasing.";
    result: "The runs finished; the curves and their summary once every run is.";
}
