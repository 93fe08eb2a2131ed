//! The chapter's figures F1–F7, computed from the labs: one file per figure, in the
//! chapter's order, then the table of targets ([`table`]) and the README section the
//! table is printed in ([`readme`]).
//!
//! | file | figure |
//! | --- | --- |
//! | `f1_ablation.rs` | F1: honest against diagonal-only Σ, claim and error |
//! | `f2_floors.rs` | F2: the map's floors after two laps |
//! | `f3_collapse.rs` | F3: the pose σ's collapse at loop closure |
//! | `f4_nees.rs` | F4: the M-run NEES band, short and long loops (exercise 5) |
//! | `f5_association.rs` | F5: gates, duplicates, wrong associations, the provisional list (exercise 7) |
//! | `f6_counting.rs` | F6: Σ entries an update and a prediction write |
//! | `f7_exits.rs` | F7: first-estimates and right-invariant linearizations (exercise 8) |
//!
//! Every number is a Monte-Carlo statistic over seeds `1..=seeds` (run i of a NEES lab
//! uses `run_seed(seed, i)`). `examples/chapter_figures.rs` prints the table, the JSON,
//! or rewrites the README's section; `tests/figures_chapter.rs` asserts every row.

use serde::{Serialize, Serializer};

use crate::labs::ClutterSweepConfig;
use crate::sim::WorldConfig;
use crate::SlamError;

mod f1_ablation;
mod f2_floors;
mod f3_collapse;
mod f4_nees;
mod f5_association;
mod f6_counting;
mod f7_exits;
mod figure_table;
pub mod readme;
pub mod table;

pub use f1_ablation::{f1, f1_pool, target as printed_target, F1};
pub use f2_floors::{f2, EastLandmark, WestLandmark, CLUSTER_SPLIT_X, F2};
pub use f3_collapse::{f3, ClosureRun, F3, F3_BLIND_STEPS, F3_WINDOW};
pub use f4_nees::{
    f4, nees_run, nees_run_with, shortest_leaving_loop, shortest_leaving_loop_with, F4Setup, LoopSweep, NeesRun, F4,
};
pub use f5_association::{f5, F5Jcbb, F5, F5_GATES};
pub use f6_counting::{f6, F6, F6_COUNTS};
pub use f7_exits::{f7, F7Variant, SweepPoint, F7, F7_VARIANTS};
pub use figure_table::{FigureTable, FigureTableMerge, FigureTablePartial, FigureTableShare, TableRun, FIGURE_NAMES};
pub use readme::WorldSummary;
pub use table::{fixed, num, Measured, Num, Row, Target};

/// Monte-Carlo sizes of one evaluation of every figure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FigureSetup {
    /// Seeds F1 pools.
    pub f1_seeds: usize,
    /// Seeds F2 averages.
    pub f2_seeds: usize,
    /// Seeds F3 takes the median of.
    pub f3_seeds: usize,
    /// F4's runs, batches, loops and sweep; F7 reuses its runs, laps and sweep batches.
    pub f4: F4Setup,
    /// Seeds F5 averages.
    pub f5_seeds: usize,
    /// F5's clutter per frame for the provisional-list comparison.
    pub f5_clutter_rate: f64,
    /// Frames of each of F5's clutter runs.
    pub f5_clutter_steps: usize,
    /// Seeds of F5's clutter sweep (exercise 7's, over `CLUTTER_SWEEP_RATES`).
    pub f5_clutter_sweep_seeds: usize,
    /// Batches of F7's comparison (its own count: its pass marks are medians, and they
    /// are what the README reports, so every evaluation uses the same batches).
    pub f7_batches: usize,
    /// Exercise 8's sweep runs from F7's loop up to this length (m)…
    pub f7_sweep_to_m: f64,
    /// …in steps of this length (m).
    pub f7_sweep_step_m: f64,
}

impl Default for FigureSetup {
    /// The sizes `chapter_figures` reports.
    fn default() -> Self {
        FigureSetup {
            f1_seeds: 20,
            f2_seeds: 20,
            f3_seeds: 20,
            f4: F4Setup::default(),
            f5_seeds: 40,
            f5_clutter_rate: 0.5,
            f5_clutter_steps: 500,
            f5_clutter_sweep_seeds: ClutterSweepConfig::default().seeds,
            f7_batches: 20,
            f7_sweep_to_m: 60.0,
            f7_sweep_step_m: 4.0,
        }
    }
}

impl FigureSetup {
    /// A quick look: the cheap figures (F1–F3, F6) at the README's sizes, the costly
    /// Monte Carlos smaller — 5 batches for F4 and F7 (3 for their sweeps), 10 seeds for
    /// F5 and 3 for its clutter sweep. Its rows are not the README's numbers (a
    /// [`FigureTable`] at these sizes says it is quick).
    pub fn quick() -> Self {
        let d = FigureSetup::default();
        FigureSetup {
            f4: F4Setup { batches: 5, sweep_batches: 3, ..d.f4 },
            f5_seeds: 10,
            f5_clutter_sweep_seeds: 3,
            f7_batches: 5,
            ..d
        }
    }
}

/// Every figure of one evaluation, and the world they ran on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figures {
    /// The world every figure ran on.
    #[serde(serialize_with = "world_summary")]
    pub world: WorldConfig,
    /// F1, the ablation.
    #[serde(rename = "F1")]
    pub f1: F1,
    /// F2, the floors.
    #[serde(rename = "F2")]
    pub f2: F2,
    /// F3, the collapse.
    #[serde(rename = "F3")]
    pub f3: F3,
    /// F4, consistency.
    #[serde(rename = "F4")]
    pub f4: F4,
    /// F5, association.
    #[serde(rename = "F5")]
    pub f5: F5,
    /// F6, counting.
    #[serde(rename = "F6")]
    pub f6: F6,
    /// F7, the first exit.
    #[serde(rename = "F7")]
    pub f7: F7,
}

fn world_summary<S: Serializer>(world: &WorldConfig, s: S) -> Result<S::Ok, S::Error> {
    WorldSummary::of(world).serialize(s)
}

/// Every figure on `world` (the chapter's apartment by default); `clock` (ms) times F6. A
/// [`FigureTable`] run to its end.
///
/// # Errors
/// Returns the first [`SlamError`] a figure gives (an invalid world or setup).
pub fn compute(world: &WorldConfig, setup: &FigureSetup, clock: &mut dyn FnMut() -> f64) -> Result<Figures, SlamError> {
    FigureTable::new(world, *setup)?.run_to_end(clock)
}

/// The JSON object `chapter_figures --json` prints.
#[derive(Serialize)]
struct FiguresJson<'a> {
    #[serde(flatten)]
    figures: &'a Figures,
    rows: Vec<table::RowJson<'a>>,
    all_pass: bool,
}

impl Figures {
    /// One JSON object: `world`, `F1` … `F7` (every figure's numbers, per batch and per
    /// seed where they are medians or means), `rows` (the table: its text, each row's
    /// pass flag, and the measured value and target behind it) and `all_pass`.
    /// Non-finite numbers are written as `null`.
    pub fn to_json(&self) -> String {
        let rows = self.rows();
        let json = FiguresJson {
            figures: self,
            rows: rows.iter().map(table::RowJson::from).collect(),
            all_pass: self.all_pass(),
        };
        serde_json::to_string(&json).expect("the figures serialize: plain structs of numbers and strings")
    }
}
