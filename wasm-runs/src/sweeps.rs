//! The exercises' long computations and the figure table for JavaScript, one class per
//! Rust runner in [`ekf_slam::labs`]: `SeedPool`, `LoopLengthSweep`, `GateSweep`,
//! `ClutterSweep`, `FigureTable`; and `defaultLoopSeed()`.
//!
//! Every class is built from a config object (every field optional, strict), advances by
//! `advance(budget)` — about `budget` work units per call, returning the progress in
//! [0, 1], 1 exactly at the end — so a worker can call it in a loop and post the
//! progress, and hands back what it has done so far (`result()`, `rows()`) as plain
//! objects. A work unit is a frame of a loop lab, a run-step of a NEES lab, or a
//! poisoned web's frame weighted by its map (`1 + (3 + 2N)² / 4096` for N landmarks), so
//! a budget buys roughly even time; adapt it to the time the last call took. The results
//! do not depend on the budgets: the same config gives the same bits, natively and here.

use wasm_bindgen::prelude::*;

use ekf_slam::labs::figures::{FigureSetup, FigureTable, FigureTableMerge, FigureTablePartial, FigureTableShare};
use ekf_slam::labs::{
    self, ClutterSweepConfig, GateSweepConfig, LoopLengthSweepConfig, NeesConfig, SeedPoolConfig, WorldConfig,
};
use ekf_slam_wasm_shared::convert::{slam_error, to_js};
use ekf_slam_wasm_shared::lab_config::{
    js_clock, read, read_base, ClutterSweepConfigJs, FigureTableConfigJs, GateSweepConfigJs, LoopLengthSweepConfigJs,
    NeesConfigJs, SeedPoolConfigJs,
};
use ekf_slam_wasm_shared::shapes::FigureRowJs;
use ekf_slam_wasm_shared::shares::{read_partial, read_share};
use ekf_slam_wasm_shared::types::*;

/// `advance`, `progress`, `isDone` and `result` of a JS class over one of the chunked
/// runners of [`ekf_slam::labs`] (its field `inner`), with the runner's docs for JS.
macro_rules! chunked_class {
    ($js:ident, $class:tt, $result:tt; advance: $advance:tt; progress: $progress:tt; result: $result_doc:tt;) => {
        #[wasm_bindgen(js_class = $class)]
        impl $js {
            #[doc = $advance]
            pub fn advance(&mut self, budget: u32) -> Result<f64, JsError> {
                self.inner.advance(budget as usize).map_err(slam_error)
            }
            #[doc = $progress]
            #[wasm_bindgen(getter)]
            pub fn progress(&self) -> f64 {
                self.inner.progress()
            }
            /// Everything is done.
            #[wasm_bindgen(getter, js_name = isDone)]
            pub fn is_done(&self) -> bool {
                self.inner.is_done()
            }
            #[doc = $result_doc]
            pub fn result(&self) -> $result {
                to_js(&self.inner.result()).into()
            }
        }
    };
}

// ------------------------------------------------------------------ configs

/// A seed pool's config from its JS form.
fn seed_pool_config(config: Option<SeedPoolConfigArg>) -> Result<SeedPoolConfig, JsError> {
    Ok(read::<SeedPoolConfigJs>(config.map(Into::into), "config")?.into())
}

/// A NEES lab's config from its JS form (the Monte Carlo a pool of workers shares).
fn nees_config(config: Option<NeesConfigArg>) -> Result<NeesConfig, JsError> {
    Ok(read::<NeesConfigJs>(config.map(Into::into), "config")?.into())
}

/// A loop-length sweep's config from its JS form.
fn loop_sweep_config(config: Option<LoopLengthSweepConfigArg>) -> Result<LoopLengthSweepConfig, JsError> {
    Ok(read::<LoopLengthSweepConfigJs>(config.map(Into::into), "config")?.into())
}

/// A gate sweep's config from its JS form: `base` over the sweep's default base.
fn gate_sweep_config(config: Option<GateSweepConfigArg>) -> Result<GateSweepConfig, JsError> {
    let c: GateSweepConfigJs = read(config.map(Into::into), "config")?;
    Ok(GateSweepConfig {
        base: read_base(&c.base, GateSweepConfig::default().base, &["seed", "gate"])?,
        gates: c.gates,
        seeds: c.seeds as usize,
        first_seed: c.first_seed,
        laps: c.laps as usize,
    })
}

/// A clutter sweep's config from its JS form: `base` over the sweep's default base.
fn clutter_sweep_config(config: Option<ClutterSweepConfigArg>) -> Result<ClutterSweepConfig, JsError> {
    let c: ClutterSweepConfigJs = read(config.map(Into::into), "config")?;
    let set = ["seed", "clutterRate", "provisional"];
    Ok(ClutterSweepConfig {
        base: read_base(&c.base, ClutterSweepConfig::default().base, &set)?,
        rates: c.rates,
        seeds: c.seeds as usize,
        first_seed: c.first_seed,
        steps: c.steps as usize,
        stop_when_list_stops_helping: c.stop_when_list_stops_helping,
    })
}

/// The figure table's setup from its JS form.
fn table_setup(config: Option<FigureTableConfigArg>) -> Result<FigureSetup, JsError> {
    let c: FigureTableConfigJs = read(config.map(Into::into), "config")?;
    Ok(if c.quick { FigureSetup::quick() } else { FigureSetup::default() })
}

// ------------------------------------------------------------------ SeedPool

/// Exercise 4 over many seeds: for seeds `firstSeed …` the loop lab's laps honest and
/// diagonal-only, per seed the claimed map σ and the map RMSE at every lap's end, pooled
/// as the figure table's F1 pools them. Config: the world's fields plus `firstSeed` (1),
/// `seeds` (20) and `laps` (2).
#[wasm_bindgen(js_name = SeedPool)]
pub struct SeedPoolJs {
    inner: labs::SeedPool,
}

#[wasm_bindgen(js_class = SeedPool)]
impl SeedPoolJs {
    /// A pool that has run nothing yet. Throws on an unknown field, a mistyped value or a
    /// value out of its domain (seeds outside 1..=1000, laps outside 1..=10, an invalid
    /// world field), naming the field.
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<SeedPoolConfigArg>) -> Result<SeedPoolJs, JsError> {
        Ok(SeedPoolJs { inner: labs::SeedPool::new(seed_pool_config(config)?).map_err(slam_error)? })
    }

    /// Finishes the seed under way (honest and ablated) and returns the progress.
    #[wasm_bindgen(js_name = stepSeed)]
    pub fn step_seed(&mut self) -> Result<f64, JsError> {
        self.inner.step_seed().map_err(slam_error)
    }

    /// Seeds finished so far.
    #[wasm_bindgen(getter, js_name = seedsDone)]
    pub fn seeds_done(&self) -> u32 {
        self.inner.seeds_done() as u32
    }
}

chunked_class! {
    SeedPoolJs, SeedPool, SeedPoolResultObject;
    advance: "Does at most `budget` frames (a seed costs 2 × laps × stepsPerLap) and returns the progress in [0, 1].";
    progress: "Frames done over frames in all, in [0, 1].";
    result: "The finished seeds and their pool.";
}

// ------------------------------------------------------------------ LoopLengthSweep

/// Exercise 5 over loop lengths: batches of M-run NEES Monte Carlos at every length of a
/// sweep, each read by the NEES lab's one rule (stays out = every step of the last third
/// outside the band). Config: the world's fields (its `straightLengthM` is swept) plus
/// `fromM` (2), `toM` (30), `stepM` (2), `runs` (40), `laps` (2), `batches` (9),
/// `firstSeed` (1), `linearization` ('standard') and `stop` ('never').
#[wasm_bindgen(js_name = LoopLengthSweep)]
pub struct LoopLengthSweepJs {
    inner: labs::LoopLengthSweep,
}

#[wasm_bindgen(js_class = LoopLengthSweep)]
impl LoopLengthSweepJs {
    /// A sweep that has run nothing yet. Throws on an unknown field, a mistyped value or
    /// a value out of its domain (a sweep of no or over 200 lengths, batches outside
    /// 1..=100, runs, laps or a world field the NEES lab refuses), naming the field.
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<LoopLengthSweepConfigArg>) -> Result<LoopLengthSweepJs, JsError> {
        Ok(LoopLengthSweepJs { inner: labs::LoopLengthSweep::new(loop_sweep_config(config)?).map_err(slam_error)? })
    }
}

chunked_class! {
    LoopLengthSweepJs, LoopLengthSweep, LoopLengthSweepResultObject;
    advance: "Does at most `budget` run-steps and returns the progress in [0, 1].";
    progress: "Run-steps done over the estimate of all of them, never decreasing.";
    result: "The finished loop lengths and what they give.";
}

// ------------------------------------------------------------------ GateSweep, ClutterSweep

/// Exercise 6 over many seeds: duplicates, wrong associations and false landmarks after
/// `laps` laps against γ_gate. Config: `base` (a `PoisonedWebConfig` without `seed` and
/// `gate`; by default the chapter's web without clutter), `gates` (3, 4, 5, 5.99, 7, 8,
/// 9.21, 11, 13, 16, 20), `seeds` (20), `firstSeed` (1), `laps` (3).
#[wasm_bindgen(js_name = GateSweep)]
pub struct GateSweepJs {
    inner: labs::GateSweep,
}

#[wasm_bindgen(js_class = GateSweep)]
impl GateSweepJs {
    /// A sweep that has run nothing yet. Throws on an unknown field (in `base` too), a
    /// mistyped value, `seed` or `gate` in `base`, or a value out of its domain (no
    /// gates, a gate the web refuses, seeds outside 1..=1000, laps outside 1..=1000),
    /// naming the field.
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<GateSweepConfigArg>) -> Result<GateSweepJs, JsError> {
        Ok(GateSweepJs { inner: labs::GateSweep::new(gate_sweep_config(config)?).map_err(slam_error)? })
    }
}

chunked_class! {
    GateSweepJs, GateSweep, GateSweepResultObject;
    advance: "Does about `budget` work units (a frame weighted by its map) and returns the progress in [0, 1].";
    progress: "Work done over the estimate of all of it, never decreasing, in [0, 1].";
    result: "The gates finished so far.";
}

/// Exercise 7 over many seeds: false landmarks after `steps` frames against the clutter
/// rate, with and without the provisional list, and the rate at which the list stops
/// helping (the filter without it keeps fewer than twice as many). Config: `base` (a
/// `PoisonedWebConfig` without `seed`, `clutterRate` and `provisional`; by default the
/// chapter's web), `rates` (0, 0.25, 0.5, 1, 1.5, 2, 3, 4, 6, 8, 10, 12, 14, 16),
/// `seeds` (10), `firstSeed` (1), `steps` (500), `stopWhenListStopsHelping` (true).
#[wasm_bindgen(js_name = ClutterSweep)]
pub struct ClutterSweepJs {
    inner: labs::ClutterSweep,
}

#[wasm_bindgen(js_class = ClutterSweep)]
impl ClutterSweepJs {
    /// A sweep that has run nothing yet. Throws on an unknown field (in `base` too), a
    /// mistyped value, `seed`, `clutterRate` or `provisional` in `base`, or a value out of
    /// its domain (no rates, a rate the world refuses, seeds outside 1..=1000, steps
    /// outside 1..=100000), naming the field.
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<ClutterSweepConfigArg>) -> Result<ClutterSweepJs, JsError> {
        Ok(ClutterSweepJs { inner: labs::ClutterSweep::new(clutter_sweep_config(config)?).map_err(slam_error)? })
    }
}

chunked_class! {
    ClutterSweepJs, ClutterSweep, ClutterSweepResultObject;
    advance: "Does about `budget` work units (a frame weighted by its map, so a budget buys about as much time at high clutter as at low) and returns the progress in [0, 1].";
    progress: "Work done over the estimate of all of it (which grows with the maps), never decreasing, in [0, 1].";
    result: "The rates finished so far.";
}

// ------------------------------------------------------------------ FigureTable

/// The chapter's figure table (F1–F7), computed by the same code as the README's
/// (`chapter_figures`) in small steps: each figure's rows appear as it completes. Config:
/// `quick` (false) — a smaller Monte Carlo whose rows say they are quick and are not the
/// README's numbers.
#[wasm_bindgen(js_name = FigureTable)]
pub struct FigureTableJs {
    inner: FigureTable,
}

#[wasm_bindgen(js_class = FigureTable)]
impl FigureTableJs {
    /// A table with nothing computed yet. Throws on an unknown field or a mistyped value.
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<FigureTableConfigArg>) -> Result<FigureTableJs, JsError> {
        Ok(FigureTableJs {
            inner: FigureTable::new(&WorldConfig::default(), table_setup(config)?).map_err(slam_error)?,
        })
    }

    /// Does about `budget` work units and returns the progress in [0, 1] (1 exactly when
    /// every figure is done). F6's timed measurement (a few ms) uses
    /// `clock` (a function returning ms) if given, else `performance.now()`.
    pub fn advance(&mut self, budget: u32, clock: Option<js_sys::Function>) -> Result<f64, JsError> {
        let mut c = js_clock(&clock);
        self.inner.advance(budget as usize, &mut c).map_err(slam_error)
    }

    /// The rows of the figures done so far, in the table's order.
    pub fn rows(&self) -> FigureRowArray {
        let quick = self.inner.is_quick();
        to_js(&self.inner.rows().iter().map(|r| FigureRowJs::new(r.printed(), quick)).collect::<Vec<_>>()).into()
    }

    /// The figures done so far, in order ("F1" …).
    #[wasm_bindgen(js_name = figuresDone)]
    pub fn figures_done(&self) -> Vec<String> {
        self.inner.figures_done().into_iter().map(String::from).collect()
    }

    /// Work done over the estimate of all of it, never decreasing.
    #[wasm_bindgen(getter)]
    pub fn progress(&self) -> f64 {
        self.inner.progress()
    }
    /// The figure under way ("F1" … "F7"); undefined once every figure is done.
    #[wasm_bindgen(getter, js_name = currentFigure)]
    pub fn current_figure(&self) -> Option<String> {
        self.inner.current_figure().map(String::from)
    }
    /// The progress of the figure under way alone, in [0, 1] (F5's clutter sweep learns
    /// its runs' cost as it goes, so the overall progress moves slowly there).
    #[wasm_bindgen(getter, js_name = figureProgress)]
    pub fn figure_progress(&self) -> f64 {
        self.inner.figure_progress()
    }
    /// Every figure is done.
    #[wasm_bindgen(getter, js_name = isDone)]
    pub fn is_done(&self) -> bool {
        self.inner.is_done()
    }
    /// The table runs the quick setting (its rows are not the README's numbers).
    #[wasm_bindgen(getter, js_name = isQuick)]
    pub fn is_quick(&self) -> bool {
        self.inner.is_quick()
    }
    /// Rows filled so far that meet their target.
    #[wasm_bindgen(getter, js_name = rowsPassed)]
    pub fn rows_passed(&self) -> u32 {
        self.inner.rows().iter().filter(|r| r.pass()).count() as u32
    }
    /// Rows filled so far (the whole table's count once it is done).
    #[wasm_bindgen(getter, js_name = rowsTotal)]
    pub fn rows_total(&self) -> u32 {
        self.inner.rows().len() as u32
    }

    /// Every figure's numbers and the table as `chapter_figures --json` prints them, once
    /// the table is done; undefined before.
    #[wasm_bindgen(js_name = toJson)]
    pub fn to_json(&self) -> Option<String> {
        self.inner.figures().map(|f| f.to_json())
    }
}

// ------------------------------------------------------------------ shares and merges

ekf_slam_wasm_shared::share_classes! {
    "a NEES lab's Monte Carlo (each of its runs a cell; the result its mean and run 0's curves and its summary, `meanNees`, `singleRunNees` and `snapshot()` of a NeesLab run to its end)";
    share NeesMonteCarloShareJs as "NeesMonteCarloShare", merge NeesMonteCarloMergeJs as "NeesMonteCarloMerge";
    runner: labs::NeesMonteCarlo, core share: labs::NeesMonteCarloShare, core merge: labs::NeesMonteCarloMerge,
    core partial: labs::NeesMonteCarloPartial;
    config: NeesConfigArg, read: nees_config;
    partial: NeesMonteCarloPartialObject, result: NeesMonteCarloResultObject;
}

ekf_slam_wasm_shared::share_classes! {
    "a seed pool";
    share SeedPoolShareJs as "SeedPoolShare", merge SeedPoolMergeJs as "SeedPoolMerge";
    runner: labs::SeedPool, core share: labs::SeedPoolShare, core merge: labs::SeedPoolMerge, core partial: labs::SeedPoolPartial;
    config: SeedPoolConfigArg, read: seed_pool_config;
    partial: SeedPoolPartialObject, result: SeedPoolResultObject;
}

ekf_slam_wasm_shared::share_classes! {
    "a loop-length sweep";
    share LoopLengthSweepShareJs as "LoopLengthSweepShare", merge LoopLengthSweepMergeJs as "LoopLengthSweepMerge";
    runner: labs::LoopLengthSweep, core share: labs::LoopLengthSweepShare, core merge: labs::LoopLengthSweepMerge,
    core partial: labs::LoopLengthSweepPartial;
    config: LoopLengthSweepConfigArg, read: loop_sweep_config;
    partial: LoopLengthSweepPartialObject, result: LoopLengthSweepResultObject;
}

ekf_slam_wasm_shared::share_classes! {
    "a gate sweep";
    share GateSweepShareJs as "GateSweepShare", merge GateSweepMergeJs as "GateSweepMerge";
    runner: labs::GateSweep, core share: labs::GateSweepShare, core merge: labs::GateSweepMerge, core partial: labs::GateSweepPartial;
    config: GateSweepConfigArg, read: gate_sweep_config;
    partial: GateSweepPartialObject, result: GateSweepResultObject;
}

ekf_slam_wasm_shared::share_classes! {
    "a clutter sweep";
    share ClutterSweepShareJs as "ClutterSweepShare", merge ClutterSweepMergeJs as "ClutterSweepMerge";
    runner: labs::ClutterSweep, core share: labs::ClutterSweepShare, core merge: labs::ClutterSweepMerge,
    core partial: labs::ClutterSweepPartial;
    config: ClutterSweepConfigArg, read: clutter_sweep_config;
    partial: ClutterSweepPartialObject, result: ClutterSweepResultObject;
}

/// Some of the figure table's cells, for one of several workers: built from the table's
/// config, a share (`{ shard: { k, of } }` or `{ cells: [i, …] }`) of its candidate cells
/// and, for F7's cells (numbered after F1–F6's), the loop F7 drives (`f7LoopM`, what a
/// `FigureTableMerge` says once F4 is in); advanced in chunks, its `result()` the partial
/// to hand to the merge.
#[wasm_bindgen(js_name = FigureTableShare)]
pub struct FigureTableShareJs {
    inner: FigureTableShare,
}

#[wasm_bindgen(js_class = FigureTableShare)]
impl FigureTableShareJs {
    /// Nothing run yet. Throws on the config as `FigureTable` does, and on a share with an
    /// index of no candidate (F7's without `f7LoopM`), an index twice, or `k ≥ of`.
    #[wasm_bindgen(constructor)]
    pub fn new(
        config: Option<FigureTableConfigArg>,
        share: ShareArg,
        f7_loop_m: Option<f64>,
    ) -> Result<FigureTableShareJs, JsError> {
        let setup = table_setup(config)?;
        let share = read_share(share.into())?;
        let inner = FigureTable::share(&WorldConfig::default(), setup, f7_loop_m, &share).map_err(slam_error)?;
        Ok(FigureTableShareJs { inner })
    }
    /// Does about `budget` work units (F6's measurement timed by `clock`, a function
    /// returning ms, if given, else `performance.now()`) and returns the share's progress
    /// in [0, 1], 1 exactly when every cell of it is done.
    pub fn advance(&mut self, budget: u32, clock: Option<js_sys::Function>) -> Result<f64, JsError> {
        let mut c = js_clock(&clock);
        self.inner.advance(budget as usize, &mut c).map_err(slam_error)
    }
}
ekf_slam_wasm_shared::share_accessors!(FigureTableShareJs as "FigureTableShare", partial: FigureTablePartialObject);

/// The figure table merged from partial results as they come (each a
/// `FigureTableShare`'s `result()`, in any order): every cell's output is taken in the
/// table's order as soon as the cells before it are in, so the rows fill figure by figure
/// as `FigureTable`'s do and end as its bits. F7's cells are candidates once F4 is in
/// (`f7LoopM`).
#[wasm_bindgen(js_name = FigureTableMerge)]
pub struct FigureTableMergeJs {
    inner: FigureTableMerge,
}

#[wasm_bindgen(js_class = FigureTableMerge)]
impl FigureTableMergeJs {
    /// A merge that has taken nothing. Throws on the config as `FigureTable` does.
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<FigureTableConfigArg>) -> Result<FigureTableMergeJs, JsError> {
        let inner = FigureTableMerge::new(&WorldConfig::default(), table_setup(config)?).map_err(slam_error)?;
        Ok(FigureTableMergeJs { inner })
    }
    /// Takes a partial result and every output the table can take now. Throws, taking
    /// nothing, on a partial of another setup, an index of no cell known (F7's before F4
    /// is in), or an output that cannot be its cell's (F7's at another loop) or differs
    /// from the one already in.
    pub fn add(&mut self, partial: FigureTablePartialObject) -> Result<(), JsError> {
        let p: FigureTablePartial = read_partial(partial.into())?;
        self.inner.add(&p).map_err(slam_error)
    }
    /// The loop F7 drives (m), once F4 is in: what a share of F7's cells is built for.
    #[wasm_bindgen(getter, js_name = f7LoopM)]
    pub fn f7_loop_m(&self) -> Option<f64> {
        self.inner.f7_loop_m()
    }
    /// The rows of the figures done so far, in the table's order.
    pub fn rows(&self) -> FigureRowArray {
        let quick = self.inner.is_quick();
        to_js(&self.inner.rows().iter().map(|r| FigureRowJs::new(r.printed(), quick)).collect::<Vec<_>>()).into()
    }
    /// The figures done so far, in order ("F1" …).
    #[wasm_bindgen(js_name = figuresDone)]
    pub fn figures_done(&self) -> Vec<String> {
        self.inner.figures_done().into_iter().map(String::from).collect()
    }
    /// The figure of cell `index` ("F1" … "F7"); undefined for no cell known.
    #[wasm_bindgen(js_name = figureOf)]
    pub fn figure_of(&self, index: u32) -> Option<String> {
        self.inner.figure_of(index as usize).map(String::from)
    }
    /// The figure the table waits for ("F1" … "F7"); undefined once every figure is done.
    #[wasm_bindgen(getter, js_name = currentFigure)]
    pub fn current_figure(&self) -> Option<String> {
        self.inner.current_figure().map(String::from)
    }
    /// The share of the figure waited for that is in, in [0, 1].
    #[wasm_bindgen(getter, js_name = figureProgress)]
    pub fn figure_progress(&self) -> f64 {
        self.inner.figure_progress()
    }
    /// The table runs the quick setting (its rows are not the README's numbers).
    #[wasm_bindgen(getter, js_name = isQuick)]
    pub fn is_quick(&self) -> bool {
        self.inner.is_quick()
    }
    /// Rows filled so far that meet their target.
    #[wasm_bindgen(getter, js_name = rowsPassed)]
    pub fn rows_passed(&self) -> u32 {
        self.inner.rows().iter().filter(|r| r.pass()).count() as u32
    }
    /// Rows filled so far (the whole table's count once it is done).
    #[wasm_bindgen(getter, js_name = rowsTotal)]
    pub fn rows_total(&self) -> u32 {
        self.inner.rows().len() as u32
    }
    /// Every figure's numbers and the table as `chapter_figures --json` prints them, once
    /// the table is done; undefined before.
    #[wasm_bindgen(js_name = toJson)]
    pub fn to_json(&self) -> Option<String> {
        self.inner.figures().map(|f| f.to_json())
    }
}
ekf_slam_wasm_shared::merge_accessors!(FigureTableMergeJs as "FigureTableMerge");
