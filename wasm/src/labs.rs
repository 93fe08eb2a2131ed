//! The four labs of the chapter's widgets for JavaScript, one class per Rust driver in
//! [`ekf_slam::labs`]: `LoopLab`, `NeesLab`, `ScalingMeter`, `PoisonedWeb`.
//!
//! Each takes a flat config object (the world's fields and the lab's own, every one
//! optional, camelCase of the Rust field names so that a domain error names the JS key),
//! `step(k)` returns a small plain snapshot, and the lab's filter is readable through the
//! same block accessors as `EkfSlam` (row-major copies, and a zero-copy packed view).

use wasm_bindgen::prelude::*;

use super::reads::{self, filter_reads};
use super::slam::WasmEkfSlam;
use ekf_slam::labs::{self, ScalingConfig, ScalingFit, ScalingPoint, WorldConfig, MAX_SCALING_LANDMARKS};
use ekf_slam::EkfSlam;
use ekf_slam_wasm_shared::convert::{array_from_js_strict, error, from_js_strict, slam_error, to_js};
use ekf_slam_wasm_shared::lab_config::{
    build, js_clock, read, LoopConfigJs, NeesConfigJs, PoisonedConfigJs, ScalingConfigJs,
};
use ekf_slam_wasm_shared::shapes::{RunDefaultsJs, WorldJs};
use ekf_slam_wasm_shared::types::*;

/// The world a lab drives in, for drawing.
fn world_js(w: &WorldConfig) -> WorldObject {
    to_js(&WorldJs::from(w)).into()
}

/// `filterCopy`, beside the filter reads of every lab class.
macro_rules! filter_copy {
    ($ty:ident, $js:ident, $what:literal) => {
        filter_reads!($ty, $js, $what);

        #[wasm_bindgen(js_class = $js)]
        impl $ty {
            #[doc = concat!("A standalone copy of ", $what, " as an `EkfSlam` (free it when done).")]
            #[wasm_bindgen(js_name = filterCopy)]
            pub fn filter_copy(&self) -> WasmEkfSlam {
                WasmEkfSlam::from_filter(self.filter().clone())
            }
        }
    };
}

// ------------------------------------------------------------------ LoopLab

/// w14.1, the loop lab: known correspondences, lap after lap, with the "diagonal only"
/// ablation. Config: the world's fields plus `seed` and `diagonalOnly`.
#[wasm_bindgen(js_name = LoopLab)]
pub struct LoopLabJs {
    inner: labs::LoopLab,
}

impl LoopLabJs {
    fn filter(&self) -> &EkfSlam {
        self.inner.filter()
    }
}

#[wasm_bindgen(js_class = LoopLab)]
impl LoopLabJs {
    /// Throws on an unknown field, a mistyped value or a value out of its domain.
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<LoopConfigArg>) -> Result<LoopLabJs, JsError> {
        Ok(LoopLabJs { inner: build::<LoopConfigJs, _, _>(config.map(Into::into), labs::LoopLab::new)? })
    }

    /// Advances k frames (k = 0 just reads) and returns the lab after them, with the
    /// events of all k frames.
    pub fn step(&mut self, k: u32) -> LoopSnapshotObject {
        to_js(&self.inner.step(k as usize)).into()
    }

    /// The current snapshot, without advancing (no events).
    pub fn snapshot(&self) -> LoopSnapshotObject {
        to_js(&self.inner.snapshot()).into()
    }

    /// The ablation switch, for the frames to come.
    #[wasm_bindgen(getter, js_name = diagonalOnly)]
    pub fn diagonal_only(&self) -> bool {
        self.inner.diagonal_only()
    }
    /// Switches the ablation for the frames to come (correlations already cut stay cut).
    #[wasm_bindgen(setter, js_name = diagonalOnly)]
    pub fn set_diagonal_only(&mut self, on: bool) {
        self.inner.set_diagonal_only(on)
    }

    /// The true pose [x, y, θ].
    #[wasm_bindgen(js_name = truePose)]
    pub fn true_pose(&self) -> Vec<f64> {
        self.inner.world().true_pose().as_slice().to_vec()
    }

    /// The world: beacons (landmark id j is beacon j), path and sensor.
    pub fn world(&self) -> WorldObject {
        world_js(self.inner.world().config())
    }
}

filter_copy!(LoopLabJs, LoopLab, "the lab's filter");

// ------------------------------------------------------------------ NeesLab

/// A NEES lab's config from its JS form.
fn nees_config(config: Option<NeesConfigArg>) -> Result<labs::NeesConfig, JsError> {
    Ok(read::<NeesConfigJs>(config.map(Into::into), "config")?.into())
}

/// w14.2, Monte-Carlo NEES: M runs of the loop, the mean pose NEES per step against its
/// χ² acceptance band. Config: the world's fields plus `seed`, `runs`, `laps` and
/// `probability`. Advance it in chunks so a page can show progress.
#[wasm_bindgen(js_name = NeesLab)]
pub struct NeesLabJs {
    inner: labs::NeesLab,
}

impl NeesLabJs {
    fn filter(&self) -> &EkfSlam {
        self.inner.filter()
    }
}

#[wasm_bindgen(js_class = NeesLab)]
impl NeesLabJs {
    /// M runs at their seeded starts. Throws on an unknown field, a mistyped value or a
    /// value out of its domain (runs outside 1..=10000, laps outside (0, 1000], a
    /// probability outside (0, 1), an invalid world field), naming the field.
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<NeesConfigArg>) -> Result<NeesLabJs, JsError> {
        Ok(NeesLabJs { inner: labs::NeesLab::new(nees_config(config)?).map_err(slam_error)? })
    }

    /// Does up to `budget` run-steps (one filter step of one run each) and returns the
    /// progress in [0, 1]. Call it once per animation frame until it returns 1.
    pub fn advance(&mut self, budget: u32) -> f64 {
        self.inner.advance(budget as usize)
    }

    /// Advances every run by k time steps and returns the summary.
    pub fn step(&mut self, k: u32) -> NeesSnapshotObject {
        to_js(&self.inner.step(k as usize)).into()
    }

    /// The current summary, without advancing.
    pub fn snapshot(&self) -> NeesSnapshotObject {
        to_js(&self.inner.snapshot()).into()
    }

    /// The M-run mean NEES per completed time step.
    #[wasm_bindgen(js_name = meanNees)]
    pub fn mean_nees(&self) -> Vec<f64> {
        self.inner.mean_nees().to_vec()
    }

    /// Run 0's NEES per step it has done.
    #[wasm_bindgen(js_name = singleRunNees)]
    pub fn single_run_nees(&self) -> Vec<f64> {
        self.inner.single_run_nees().to_vec()
    }

    /// [lo, hi], the acceptance band of the M-run mean.
    pub fn band(&self) -> Vec<f64> {
        let (a, b) = self.inner.band();
        vec![a, b]
    }

    /// [lo, hi], the acceptance band of a single run.
    #[wasm_bindgen(js_name = singleBand)]
    pub fn single_band(&self) -> Vec<f64> {
        let (a, b) = self.inner.single_band();
        vec![a, b]
    }

    /// Run-steps done over run-steps in total, in [0, 1].
    #[wasm_bindgen(getter)]
    pub fn progress(&self) -> f64 {
        self.inner.progress()
    }

    /// Every run has done every step.
    #[wasm_bindgen(getter, js_name = isDone)]
    pub fn is_done(&self) -> bool {
        self.inner.is_done()
    }

    /// Time steps each run takes: ⌈laps × stepsPerLap⌉.
    #[wasm_bindgen(getter, js_name = stepsPerRun)]
    pub fn steps_per_run(&self) -> u32 {
        self.inner.steps_per_run() as u32
    }

    /// Run `run`'s pose estimate [x, y, θ]. Throws when run ≥ runs.
    #[wasm_bindgen(js_name = runPose)]
    pub fn run_pose(&self, run: u32) -> Result<Vec<f64>, JsError> {
        let f = self.inner.run_filter(run as usize).ok_or_else(|| error(format!("run {run} is out of range")))?;
        Ok(f.mean()[..3].to_vec())
    }

    /// Run `run`'s true pose [x, y, θ]. Throws when run ≥ runs.
    #[wasm_bindgen(js_name = runTruePose)]
    pub fn run_true_pose(&self, run: u32) -> Result<Vec<f64>, JsError> {
        let w = self.inner.run_world(run as usize).ok_or_else(|| error(format!("run {run} is out of range")))?;
        Ok(w.true_pose().as_slice().to_vec())
    }

    /// Run `run`'s Σxx, 3 × 3 row-major. Throws when run ≥ runs.
    #[wasm_bindgen(js_name = runPoseCovariance)]
    pub fn run_pose_covariance(&self, run: u32) -> Result<Vec<f64>, JsError> {
        let f = self.inner.run_filter(run as usize).ok_or_else(|| error(format!("run {run} is out of range")))?;
        Ok(reads::pose_covariance(f))
    }

    /// The world of every run.
    pub fn world(&self) -> WorldObject {
        world_js(&self.inner.config().world)
    }
}

filter_copy!(NeesLabJs, NeesLab, "run 0's filter");

// ------------------------------------------------------------------ NeesLab statics

#[wasm_bindgen(js_class = NeesLab)]
impl NeesLabJs {
    /// [lo, hi], the acceptance band with probability `probability` (default 0.95) of
    /// the mean of `runs` pose NEES values. Throws for runs outside 1..=10000 or a
    /// probability outside (0, 1).
    #[wasm_bindgen(js_name = meanBand)]
    pub fn mean_band(runs: u32, probability: Option<f64>) -> Result<Vec<f64>, JsError> {
        let (lo, hi) = labs::nees_band(runs as usize, probability.unwrap_or(0.95)).map_err(slam_error)?;
        Ok(vec![lo, hi])
    }

    /// The fewest runs whose band (same probability, default 0.95) is at most `fraction`
    /// (default 0.5) times as wide as the band of `runs` runs, from the χ² quantiles.
    /// Throws for runs outside 1..=10000, a probability outside (0, 1) or a fraction
    /// outside [0.05, 1].
    #[wasm_bindgen(js_name = runsForBandFraction)]
    pub fn runs_for_band_fraction(runs: u32, probability: Option<f64>, fraction: Option<f64>) -> Result<f64, JsError> {
        labs::runs_for_band_fraction(runs as usize, probability.unwrap_or(0.95), fraction.unwrap_or(0.5))
            .map(|m| m as f64)
            .map_err(slam_error)
    }
}

// ------------------------------------------------------------------ defaultLoopSeed

/// The loop lab's default seed: the smallest seed whose one lap of the chapter's
/// apartment shows the numbers the chapter prints — every claim, error and ratio of the
/// honest and the diagonal-only filter inside its range (`chapterNumbers()`; searched once,
/// then remembered). A `LoopLab`
/// built without a `seed` uses it.
#[wasm_bindgen(js_name = defaultLoopSeed)]
pub fn default_loop_seed() -> f64 {
    labs::default_loop_seed() as f64
}

// ------------------------------------------------------------------ chapterNumbers

/// What the chapter prints about one lap of the loop lab — the lap's length in frames and
/// the honest and diagonal-only filters' claimed map σ, map RMSE and ratio — each with
/// the range ours must land in: the figure table's F1 targets, for a page to set beside
/// its own numbers.
#[wasm_bindgen(js_name = chapterNumbers)]
pub fn chapter_numbers() -> ChapterNumbersObject {
    to_js(&labs::chapter::LAP).into()
}

// ------------------------------------------------------------------ runDefaults

/// The defaults of the runs module's `SeedPool` (seeds, laps) and `LoopLengthSweep` (runs,
/// batches), the seeds per gate of the figure table's F5 (which a widget's gate sweep
/// runs, so that its numbers are the table's), the chapter's γ_gate as it prints it
/// (9.21) and F5's gates (exercise 6's, and the chapter's): the package's own, for a
/// widget to name on its controls without fetching the runs module.
#[wasm_bindgen(js_name = runDefaults)]
pub fn run_defaults() -> RunDefaultsObject {
    to_js(&RunDefaultsJs::new()).into()
}

/// Where the *last third* of `n` steps begins, numbered from 1 like the steps: the first
/// of the last ⌊n/3⌋ steps, whose mean NEES `lastThirdMean` averages and `staysOut` reads
/// (n + 1 under three steps, when the last third is empty).
#[wasm_bindgen(js_name = lastThirdStart)]
pub fn last_third_start(n: u32) -> u32 {
    labs::last_third_start(n as usize) as u32 + 1
}

// ------------------------------------------------------------------ ScalingMeter

/// w14.3, the scaling meter: dense filters of N landmarks, timed observation updates,
/// and a quadratic fit. Config: `landmarkCounts`, `updatesPerPoint`, `seed`. Timing uses `clock` (a function returning milliseconds) if given, else
/// `performance.now()`.
#[wasm_bindgen(js_name = ScalingMeter)]
pub struct ScalingMeterJs {
    inner: labs::ScalingMeter,
    /// Only for the block reads before the first measurement: an empty default filter.
    empty: EkfSlam,
}

impl ScalingMeterJs {
    fn filter(&self) -> &EkfSlam {
        self.inner.filter().unwrap_or(&self.empty)
    }
}

#[wasm_bindgen(js_class = ScalingMeter)]
impl ScalingMeterJs {
    /// A meter with nothing measured yet. Throws on an unknown field, a mistyped value, an
    /// N outside 1..=`ScalingMeter.maxLandmarks` or `updatesPerPoint` outside 1..=100000.
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<ScalingConfigArg>) -> Result<ScalingMeterJs, JsError> {
        let c: ScalingConfigJs = read(config.map(Into::into), "config")?;
        let config = ScalingConfig::from(c);
        let empty = EkfSlam::new(ekf_slam::filter::Config::default()).map_err(slam_error)?;
        Ok(ScalingMeterJs { inner: labs::ScalingMeter::new(config).map_err(slam_error)?, empty })
    }

    /// Measures the next N of the schedule and returns its point; undefined once the
    /// schedule is done.
    pub fn step(&mut self, clock: Option<js_sys::Function>) -> Option<ScalingPointObject> {
        let mut c = js_clock(&clock);
        self.inner.step(&mut c).map(|p| to_js(&p).into())
    }

    /// Measures N landmarks now (outside the schedule), timing `updates` observation
    /// updates (default: the config's `updatesPerPoint`). Throws when N or `updates` is
    /// out of range.
    pub fn measure(
        &mut self,
        n: u32,
        clock: Option<js_sys::Function>,
        updates: Option<u32>,
    ) -> Result<ScalingPointObject, JsError> {
        let mut c = js_clock(&clock);
        let updates = updates.map_or(self.inner.config().updates_per_point, |u| u as usize);
        let p = self.inner.measure_with(n as usize, updates, &mut c).map_err(slam_error)?;
        Ok(to_js(&p).into())
    }

    /// The meter's fit (see `fit()`) over any points, e.g. the fastest of several
    /// meters' repeats. Throws when an entry is not a point; undefined with too few.
    #[wasm_bindgen(js_name = fitPoints)]
    pub fn fit_points(points: ScalingPointArray) -> Result<Option<ScalingFitObject>, JsError> {
        let pts: Vec<ScalingPoint> = array_from_js_strict(&points.into(), "points")?;
        Ok(labs::fit_points(&pts).map(|f| to_js(&f).into()))
    }

    /// Every point measured so far.
    pub fn points(&self) -> ScalingPointArray {
        to_js(self.inner.points()).into()
    }

    /// ms ≈ c0 + c1 N + c2 N² and the log-log slope, or undefined with too few points.
    pub fn fit(&self) -> Option<ScalingFitObject> {
        self.inner.fit().map(|f| to_js(&f).into())
    }

    /// Points of the schedule still to measure.
    #[wasm_bindgen(getter)]
    pub fn remaining(&self) -> u32 {
        self.inner.remaining() as u32
    }

    /// The fitted curve at N: c0 + c1 N + c2 N², in ms, for a fit from `fit()` or
    /// `fitPoints()` (N need not be an integer). Throws when `fit` is not a `ScalingFit`.
    #[wasm_bindgen(js_name = predictMs)]
    pub fn predict_ms(fit: ScalingFitObject, n: f64) -> Result<f64, JsError> {
        let f: ScalingFit = from_js_strict(&fit.into(), "fit")?;
        Ok(f.predict_ms(n))
    }

    /// The largest N the meter measures (a larger one in `landmarkCounts` or `measure`
    /// throws): beyond it a dense Σ would pass 512 MB.
    #[wasm_bindgen(getter, js_name = maxLandmarks)]
    pub fn max_landmarks() -> u32 {
        MAX_SCALING_LANDMARKS as u32
    }
}

filter_copy!(ScalingMeterJs, ScalingMeter, "the last filter measured (an empty one before the first)");

// ------------------------------------------------------------------ PoisonedWeb

/// w14.4, the poisoned web: unknown correspondences with clutter; gates, the provisional
/// list and existence against duplicates and false landmarks. Config: the world's fields
/// (with clutter by default) plus `seed`, `gate` (a χ²(2) value), `newOverGate`,
/// `provisional`, `metric` and `association` (`'individual'` or `'jcbb'`).
#[wasm_bindgen(js_name = PoisonedWeb)]
pub struct PoisonedWebJs {
    inner: labs::PoisonedWeb,
}

impl PoisonedWebJs {
    fn filter(&self) -> &EkfSlam {
        self.inner.filter()
    }
}

#[wasm_bindgen(js_class = PoisonedWeb)]
impl PoisonedWebJs {
    /// The world at its start and a filter with an empty map. Throws on an unknown
    /// field, a mistyped value or a value out of its domain (a gate that is not a
    /// positive χ² value, `newOverGate` ≤ 1, an invalid world field), naming the field.
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<PoisonedConfigArg>) -> Result<PoisonedWebJs, JsError> {
        Ok(PoisonedWebJs { inner: build::<PoisonedConfigJs, _, _>(config.map(Into::into), labs::PoisonedWeb::new)? })
    }

    /// Advances k frames and returns the lab after them, with every event of the k
    /// frames labelled by the truth.
    pub fn step(&mut self, k: u32) -> PoisonedSnapshotObject {
        to_js(&self.inner.step(k as usize)).into()
    }

    /// The current state, without advancing (no events).
    pub fn snapshot(&self) -> PoisonedSnapshotObject {
        to_js(&self.inner.snapshot()).into()
    }

    /// Per landmark slot: where it came from and whether it is a duplicate or false.
    pub fn landmarks(&self) -> LandmarkStatusArray {
        to_js(&self.inner.landmarks()).into()
    }

    /// The true pose [x, y, θ].
    #[wasm_bindgen(js_name = truePose)]
    pub fn true_pose(&self) -> Vec<f64> {
        self.inner.world().true_pose().as_slice().to_vec()
    }

    /// The world: beacons, path, sensor, the lap polyline and the box worth drawing.
    pub fn world(&self) -> WorldObject {
        world_js(self.inner.world().config())
    }
}

filter_copy!(PoisonedWebJs, PoisonedWeb, "the lab's filter");
