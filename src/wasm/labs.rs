//! The four labs of the chapter's widgets for JavaScript, one class per Rust driver in
//! [`crate::labs`]: `LoopLab`, `NeesLab`, `ScalingMeter`, `PoisonedWeb`.
//!
//! Each takes a flat config object (the world's fields and the lab's own, every one
//! optional, camelCase of the Rust field names so that a domain error names the JS key),
//! `step(k)` returns a small plain snapshot, and the lab's filter is readable through the
//! same block accessors as `EkfSlam` (row-major copies, and a zero-copy packed view).

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

use super::config::Metric;
use super::convert::{array_from_js_strict, error, from_js_strict, slam_error, to_js};
use super::slam::{self as s, EventJs};
use super::types::*;
use crate::labs::{
    self, Detection, LoopConfig, LoopSnapshot, NeesConfig, NeesSnapshot, PoisonedConfig, PoisonedSnapshot,
    ScalingConfig, ScalingFit, ScalingPoint, WebEvent, WorldConfig,
};
use crate::EkfSlam;

/// Declares a lab config struct: the world's fields, then the lab's own.
macro_rules! lab_config {
    ($(#[$meta:meta])* $name:ident { $($(#[$fm:meta])* $field:ident : $ty:ty,)* }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Default, Deserialize)]
        #[serde(deny_unknown_fields, rename_all = "camelCase")]
        pub struct $name {
            beacons: Option<Vec<[f64; 2]>>,
            straight_length_m: Option<f64>,
            turn_radius_m: Option<f64>,
            speed: Option<f64>,
            dt: Option<f64>,
            lookahead_m: Option<f64>,
            along_track: Option<f64>,
            cross_track: Option<f64>,
            heading_per_metre: Option<f64>,
            heading_per_radian: Option<f64>,
            sigma_r: Option<f64>,
            sigma_phi: Option<f64>,
            max_range: Option<f64>,
            field_of_view: Option<f64>,
            clutter_rate: Option<f64>,
            detection_probability: Option<f64>,
            initial_sigma: Option<[f64; 3]>,
            $($(#[$fm])* $field: $ty,)*
        }

        impl $name {
            /// `base` with every world field given here overridden.
            fn world(&self, base: WorldConfig) -> WorldConfig {
                let mut w = base;
                macro_rules! set {
                    ($dst:expr, $src:expr) => {
                        if let Some(v) = $src.clone() {
                            $dst = v;
                        }
                    };
                }
                set!(w.beacons, self.beacons.clone());
                set!(w.straight_length_m, self.straight_length_m);
                set!(w.turn_radius_m, self.turn_radius_m);
                set!(w.speed, self.speed);
                set!(w.dt, self.dt);
                set!(w.lookahead_m, self.lookahead_m);
                set!(w.noise.along_track, self.along_track);
                set!(w.noise.cross_track, self.cross_track);
                set!(w.noise.heading_per_metre, self.heading_per_metre);
                set!(w.noise.heading_per_radian, self.heading_per_radian);
                set!(w.noise.sigma_r, self.sigma_r);
                set!(w.noise.sigma_phi, self.sigma_phi);
                set!(w.sensor.max_range, self.max_range);
                set!(w.sensor.field_of_view, self.field_of_view);
                set!(w.clutter_rate, self.clutter_rate);
                set!(w.detection_probability, self.detection_probability);
                set!(w.initial_sigma, self.initial_sigma);
                w
            }
        }
    };
}

lab_config!(LoopConfigJs {
    seed: Option<u64>,
    diagonal_only: Option<bool>,
});

lab_config!(NeesConfigJs {
    seed: Option<u64>,
    runs: Option<u32>,
    laps: Option<f64>,
    probability: Option<f64>,
    linearization: Option<super::config::LinearizationJs>,
});

lab_config!(PoisonedConfigJs {
    seed: Option<u64>,
    gate: Option<f64>,
    new_over_gate: Option<f64>,
    provisional: Option<bool>,
    metric: Option<Metric>,
});

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
struct ScalingConfigJs {
    landmark_counts: Option<Vec<u32>>,
    updates_per_point: Option<u32>,
    seed: Option<u64>,
}

/// Reads an optional config object strictly (`undefined`/`null` → all defaults).
fn read<T: serde::de::DeserializeOwned + Default>(v: Option<JsValue>, what: &str) -> Result<T, JsError> {
    match v {
        Some(v) if !v.is_undefined() && !v.is_null() => from_js_strict(&v, what),
        _ => Ok(T::default()),
    }
}

// ------------------------------------------------------------------ snapshot shapes

#[derive(Serialize)]
struct DetectionJs {
    r: f64,
    phi: f64,
    /// The true beacon index; absent for clutter.
    #[serde(skip_serializing_if = "Option::is_none")]
    beacon: Option<u32>,
}

fn detections(d: &[Detection]) -> Vec<DetectionJs> {
    d.iter().map(|d| DetectionJs { r: d.range, phi: d.bearing, beacon: d.beacon.map(|b| b as u32) }).collect()
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct LoopSnapshotJs {
    step: u32,
    laps: f64,
    true_pose: [f64; 3],
    pose: [f64; 3],
    pose_covariance: [f64; 9],
    pose_sigma_m: f64,
    heading_sigma_rad: f64,
    claimed_map_sigma_m: f64,
    map_rmse_m: f64,
    landmark_count: u32,
    nees: f64,
    entries_touched: f64,
    blind_steps: u32,
    rejected_frames: u32,
    detections: Vec<DetectionJs>,
    events: Vec<EventJs>,
}

impl From<&LoopSnapshot> for LoopSnapshotJs {
    fn from(s: &LoopSnapshot) -> Self {
        LoopSnapshotJs {
            step: s.step as u32,
            laps: s.laps,
            true_pose: s.true_pose,
            pose: s.pose,
            pose_covariance: s.pose_covariance,
            pose_sigma_m: s.pose_sigma_m,
            heading_sigma_rad: s.heading_sigma_rad,
            claimed_map_sigma_m: s.claimed_map_sigma_m,
            map_rmse_m: s.map_rmse_m,
            landmark_count: s.landmark_count as u32,
            nees: s.nees,
            entries_touched: s.entries_touched as f64,
            blind_steps: s.blind_steps as u32,
            rejected_frames: s.rejected_frames as u32,
            detections: detections(&s.detections),
            events: s.events.iter().map(EventJs::from).collect(),
        }
    }
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct NeesSnapshotJs {
    steps_done: u32,
    steps_per_run: u32,
    progress: f64,
    mean_nees: f64,
    single_nees: f64,
    band: [f64; 2],
    single_band: [f64; 2],
    inside_fraction: f64,
}

impl From<&NeesSnapshot> for NeesSnapshotJs {
    fn from(s: &NeesSnapshot) -> Self {
        NeesSnapshotJs {
            steps_done: s.steps_done as u32,
            steps_per_run: s.steps_per_run as u32,
            progress: s.progress,
            mean_nees: s.mean_nees,
            single_nees: s.single_nees,
            band: s.band,
            single_band: s.single_band,
            inside_fraction: s.inside_fraction,
        }
    }
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct ScalingPointJs {
    landmarks: u32,
    dim: u32,
    entries_per_update: f64,
    entries_per_prediction: f64,
    ms_per_update: f64,
    updates: u32,
    covariance_bytes: f64,
}

/// A `ScalingPoint` read back from JS (what `measure()` returned), for `fitPoints`.
#[derive(Default, Deserialize)]
#[serde(rename_all = "camelCase")]
struct ScalingPointInJs {
    landmarks: Option<u32>,
    dim: Option<u32>,
    entries_per_update: Option<f64>,
    entries_per_prediction: Option<f64>,
    ms_per_update: Option<f64>,
    updates: Option<u32>,
    covariance_bytes: Option<f64>,
}

impl From<&ScalingPoint> for ScalingPointJs {
    fn from(p: &ScalingPoint) -> Self {
        ScalingPointJs {
            landmarks: p.landmarks as u32,
            dim: p.dim as u32,
            entries_per_update: p.entries_per_update as f64,
            entries_per_prediction: p.entries_per_prediction as f64,
            ms_per_update: p.ms_per_update,
            updates: p.updates as u32,
            covariance_bytes: p.covariance_bytes as f64,
        }
    }
}

#[derive(Serialize)]
struct ScalingFitJs {
    c0: f64,
    c1: f64,
    c2: f64,
    exponent: f64,
}

impl From<&ScalingFit> for ScalingFitJs {
    fn from(f: &ScalingFit) -> Self {
        ScalingFitJs { c0: f.c0, c1: f.c1, c2: f.c2, exponent: f.exponent }
    }
}

/// A filter event with the truth behind it: the event's own keys (as [`EventJs`] writes
/// them), then `beacon` (absent for clutter) and `wrong`.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct WebEventJs {
    #[serde(flatten)]
    event: EventJs,
    #[serde(skip_serializing_if = "Option::is_none")]
    beacon: Option<u32>,
    wrong: bool,
}

impl From<&WebEvent> for WebEventJs {
    fn from(w: &WebEvent) -> Self {
        WebEventJs { event: EventJs::from(&w.event), beacon: w.beacon.map(|b| b as u32), wrong: w.wrong }
    }
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct PoisonedSnapshotJs {
    step: u32,
    laps: f64,
    true_pose: [f64; 3],
    pose: [f64; 3],
    gate: f64,
    new_threshold: f64,
    landmark_count: u32,
    candidate_count: u32,
    duplicates: u32,
    false_landmarks: u32,
    wrong_associations: u32,
    retirements: u32,
    births: u32,
    matches: u32,
    rejections: u32,
    rejected_frames: u32,
    detections: Vec<DetectionJs>,
    events: Vec<WebEventJs>,
}

impl From<&PoisonedSnapshot> for PoisonedSnapshotJs {
    fn from(s: &PoisonedSnapshot) -> Self {
        PoisonedSnapshotJs {
            step: s.step as u32,
            laps: s.laps,
            true_pose: s.true_pose,
            pose: s.pose,
            gate: s.gate,
            new_threshold: s.new_threshold,
            landmark_count: s.landmark_count as u32,
            candidate_count: s.candidate_count as u32,
            duplicates: s.duplicates as u32,
            false_landmarks: s.false_landmarks as u32,
            wrong_associations: s.wrong_associations as u32,
            retirements: s.retirements as u32,
            births: s.births as u32,
            matches: s.matches as u32,
            rejections: s.rejections as u32,
            rejected_frames: s.rejected_frames as u32,
            detections: detections(&s.detections),
            events: s.events.iter().map(WebEventJs::from).collect(),
        }
    }
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct LandmarkStatusJs {
    id: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    origin: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nearest_beacon: Option<u32>,
    duplicate: bool,
    false_landmark: bool,
    existence: f64,
}

/// The world a lab drives in, for drawing: beacons, the stadium path and its length.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct WorldJs {
    beacons: Vec<[f64; 2]>,
    straight_length_m: f64,
    turn_radius_m: f64,
    perimeter_m: f64,
    steps_per_lap: u32,
    dt: f64,
    max_range: f64,
    field_of_view: f64,
}

fn world_js(w: &WorldConfig) -> WorldObject {
    to_js(&WorldJs {
        beacons: w.beacons.clone(),
        straight_length_m: w.straight_length_m,
        turn_radius_m: w.turn_radius_m,
        perimeter_m: w.lap_length_m(),
        steps_per_lap: w.steps_per_lap() as u32,
        dt: w.dt,
        max_range: w.sensor.max_range,
        field_of_view: w.sensor.field_of_view,
    })
    .into()
}

/// labs::state_hash as 16 hex digits (a u64 does not fit a JS number).
pub fn hash_hex(f: &EkfSlam) -> String {
    format!("{:016x}", labs::state_hash(f))
}

/// The block reads every lab offers over its filter, in one `impl` per class.
macro_rules! filter_reads {
    ($ty:ident, $js:ident, $what:literal) => {
        #[wasm_bindgen(js_class = $js)]
        impl $ty {
            #[doc = concat!("μ of ", $what, ", length `dim` (see `EkfSlam.mean`).")]
            pub fn mean(&self) -> Vec<f64> {
                self.filter().mean().to_vec()
            }
            #[doc = concat!("Σ of ", $what, ", dim × dim row-major.")]
            pub fn covariance(&self) -> Vec<f64> {
                s::covariance_dense(self.filter())
            }
            #[doc = concat!("Σ's packed lower triangle of ", $what, ", zero-copy: (i, j), i ≥ j, at ")]
            #[doc = "`i * (i + 1) / 2 + j`. Invalid after the next call that can allocate (wasm memory"]
            #[doc = "growth detaches it; a birth may move it): re-acquire it every frame."]
            #[wasm_bindgen(js_name = covarianceView)]
            pub fn covariance_view(&self) -> js_sys::Float64Array {
                // SAFETY: as EkfSlam.covarianceView: JS re-acquires it after every mutating call.
                unsafe { js_sys::Float64Array::view(self.filter().packed_covariance()) }
            }
            /// Σxx, 3 × 3 row-major.
            #[wasm_bindgen(js_name = poseCovariance)]
            pub fn pose_covariance(&self) -> Vec<f64> {
                s::pose_covariance(self.filter())
            }
            /// m_j = (x, y) of landmark slot j. Throws when out of range.
            #[wasm_bindgen(js_name = landmarkMean)]
            pub fn landmark_mean(&self, j: u32) -> Result<Vec<f64>, JsError> {
                s::landmark_mean(self.filter(), j)
            }
            /// Σ_jj, 2 × 2 row-major. Throws when out of range.
            #[wasm_bindgen(js_name = landmarkCovariance)]
            pub fn landmark_covariance(&self, j: u32) -> Result<Vec<f64>, JsError> {
                s::landmark_covariance(self.filter(), j)
            }
            /// Σ_xj, 3 × 2 row-major ((x, y, θ) × (mₓ, mᵧ)). Throws when out of range.
            #[wasm_bindgen(js_name = crossCovariance)]
            pub fn cross_covariance(&self, j: u32) -> Result<Vec<f64>, JsError> {
                s::cross_covariance(self.filter(), j)
            }
            /// The correlation matrix, dim × dim row-major.
            pub fn correlation(&self) -> Vec<f64> {
                s::correlation(self.filter())
            }
            /// Landmark ids by slot.
            #[wasm_bindgen(js_name = landmarkIds)]
            pub fn landmark_ids(&self) -> Vec<u32> {
                self.filter().landmark_ids()
            }
            /// 3 + 2N.
            #[wasm_bindgen(getter)]
            pub fn dim(&self) -> u32 {
                self.filter().dim() as u32
            }
            /// N.
            #[wasm_bindgen(getter, js_name = landmarkCount)]
            pub fn landmark_count(&self) -> u32 {
                self.filter().landmark_count() as u32
            }
            /// Σ entries written so far.
            #[wasm_bindgen(getter, js_name = entriesTouched)]
            pub fn entries_touched(&self) -> f64 {
                self.filter().entries_touched() as f64
            }
            /// FNV-1a over the bits of μ and packed Σ, 16 hex digits: equal on every
            /// platform for the same config and seed.
            #[wasm_bindgen(js_name = stateHash)]
            pub fn state_hash(&self) -> String {
                hash_hex(self.filter())
            }
            #[doc = concat!("A standalone copy of ", $what, " (free it when done).")]
            #[wasm_bindgen(js_name = filterCopy)]
            pub fn filter_copy(&self) -> s::WasmEkfSlam {
                s::WasmEkfSlam::from_filter(self.filter().clone())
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
        let c: LoopConfigJs = read(config.map(Into::into), "config")?;
        let d = LoopConfig::default();
        let config = LoopConfig {
            world: c.world(d.world),
            seed: c.seed.unwrap_or(d.seed),
            diagonal_only: c.diagonal_only.unwrap_or(d.diagonal_only),
        };
        Ok(LoopLabJs { inner: labs::LoopLab::new(config).map_err(slam_error)? })
    }

    /// Advances k frames (k = 0 just reads) and returns the lab after them, with the
    /// events of all k frames.
    pub fn step(&mut self, k: u32) -> LoopSnapshotObject {
        to_js(&LoopSnapshotJs::from(&self.inner.step(k as usize))).into()
    }

    /// The current snapshot, without advancing (no events).
    pub fn snapshot(&self) -> LoopSnapshotObject {
        to_js(&LoopSnapshotJs::from(&self.inner.snapshot())).into()
    }

    /// The ablation switch, for the frames to come.
    #[wasm_bindgen(getter, js_name = diagonalOnly)]
    pub fn diagonal_only(&self) -> bool {
        self.inner.diagonal_only()
    }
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

filter_reads!(LoopLabJs, LoopLab, "the lab's filter");

// ------------------------------------------------------------------ NeesLab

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
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<NeesConfigArg>) -> Result<NeesLabJs, JsError> {
        let c: NeesConfigJs = read(config.map(Into::into), "config")?;
        let d = NeesConfig::default();
        let config = NeesConfig {
            world: c.world(d.world),
            seed: c.seed.unwrap_or(d.seed),
            runs: c.runs.map_or(d.runs, |r| r as usize),
            laps: c.laps.unwrap_or(d.laps),
            probability: c.probability.unwrap_or(d.probability),
            linearization: c.linearization.map_or(d.linearization, Into::into),
        };
        Ok(NeesLabJs { inner: labs::NeesLab::new(config).map_err(slam_error)? })
    }

    /// Does up to `budget` run-steps (one filter step of one run each) and returns the
    /// progress in [0, 1]. Call it once per animation frame until it returns 1.
    pub fn advance(&mut self, budget: u32) -> f64 {
        self.inner.advance(budget as usize)
    }

    /// Advances every run by k time steps and returns the summary.
    pub fn step(&mut self, k: u32) -> NeesSnapshotObject {
        to_js(&NeesSnapshotJs::from(&self.inner.step(k as usize))).into()
    }

    pub fn snapshot(&self) -> NeesSnapshotObject {
        to_js(&NeesSnapshotJs::from(&self.inner.snapshot())).into()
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

    #[wasm_bindgen(getter)]
    pub fn progress(&self) -> f64 {
        self.inner.progress()
    }

    #[wasm_bindgen(getter, js_name = isDone)]
    pub fn is_done(&self) -> bool {
        self.inner.is_done()
    }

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
        Ok(s::pose_covariance(f))
    }

    /// The world of every run.
    pub fn world(&self) -> WorldObject {
        world_js(&self.inner.config().world)
    }
}

filter_reads!(NeesLabJs, NeesLab, "run 0's filter");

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

/// Calls a JS clock, or `performance.now()`; NaN if neither is callable.
fn js_clock(clock: &Option<js_sys::Function>) -> impl FnMut() -> f64 + '_ {
    let perf = js_sys::Reflect::get(&js_sys::global(), &"performance".into()).ok();
    move || {
        let r = match clock {
            Some(f) => f.call0(&JsValue::UNDEFINED),
            None => match &perf {
                Some(p) => js_sys::Reflect::get(p, &"now".into())
                    .and_then(|now| now.dyn_into::<js_sys::Function>())
                    .and_then(|now| now.call0(p)),
                None => Ok(JsValue::from(f64::NAN)),
            },
        };
        r.ok().and_then(|v| v.as_f64()).unwrap_or(f64::NAN)
    }
}

#[wasm_bindgen(js_class = ScalingMeter)]
impl ScalingMeterJs {
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<ScalingConfigArg>) -> Result<ScalingMeterJs, JsError> {
        let c: ScalingConfigJs = read(config.map(Into::into), "config")?;
        let d = ScalingConfig::default();
        let config = ScalingConfig {
            landmark_counts: c.landmark_counts.map_or(d.landmark_counts, |v| v.iter().map(|&n| n as usize).collect()),
            updates_per_point: c.updates_per_point.map_or(d.updates_per_point, |u| u as usize),
            seed: c.seed.unwrap_or(d.seed),
        };
        let empty = EkfSlam::new(crate::filter::Config::default()).map_err(slam_error)?;
        Ok(ScalingMeterJs { inner: labs::ScalingMeter::new(config).map_err(slam_error)?, empty })
    }

    /// Measures the next N of the schedule and returns its point; undefined once the
    /// schedule is done.
    pub fn step(&mut self, clock: Option<js_sys::Function>) -> Option<ScalingPointObject> {
        let mut c = js_clock(&clock);
        self.inner.step(&mut c).map(|p| to_js(&ScalingPointJs::from(&p)).into())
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
        Ok(to_js(&ScalingPointJs::from(&p)).into())
    }

    /// The meter's fit (see `fit()`) over any points, e.g. the fastest of several
    /// meters' repeats. Throws when an entry is not a point; undefined with too few.
    #[wasm_bindgen(js_name = fitPoints)]
    pub fn fit_points(points: ScalingPointArray) -> Result<Option<ScalingFitObject>, JsError> {
        let read: Vec<ScalingPointInJs> = array_from_js_strict(&points.into(), "points")?;
        let mut pts = Vec::with_capacity(read.len());
        for (i, p) in read.iter().enumerate() {
            let (Some(n), Some(ms)) = (p.landmarks, p.ms_per_update) else {
                return Err(error(format!("points[{i}] needs `landmarks` and `msPerUpdate`")));
            };
            pts.push(ScalingPoint {
                landmarks: n as usize,
                dim: p.dim.map_or(3 + 2 * n as usize, |d| d as usize),
                entries_per_update: p.entries_per_update.unwrap_or(0.0) as u64,
                entries_per_prediction: p.entries_per_prediction.unwrap_or(0.0) as u64,
                ms_per_update: ms,
                updates: p.updates.unwrap_or(0) as usize,
                covariance_bytes: p.covariance_bytes.unwrap_or(0.0) as usize,
            });
        }
        Ok(labs::fit_points(&pts).map(|f| to_js(&ScalingFitJs::from(&f)).into()))
    }

    /// Every point measured so far.
    pub fn points(&self) -> ScalingPointArray {
        to_js(&self.inner.points().iter().map(ScalingPointJs::from).collect::<Vec<_>>()).into()
    }

    /// ms ≈ c0 + c1 N + c2 N² and the log-log slope, or undefined with too few points.
    pub fn fit(&self) -> Option<ScalingFitObject> {
        self.inner.fit().map(|f| to_js(&ScalingFitJs::from(&f)).into())
    }

    /// Points of the schedule still to measure.
    #[wasm_bindgen(getter)]
    pub fn remaining(&self) -> u32 {
        self.inner.remaining() as u32
    }
}

filter_reads!(ScalingMeterJs, ScalingMeter, "the last filter measured (an empty one before the first)");

// ------------------------------------------------------------------ PoisonedWeb

/// w14.4, the poisoned web: unknown correspondences with clutter; gates, the provisional
/// list and existence against duplicates and false landmarks. Config: the world's fields
/// (with clutter by default) plus `seed`, `gate` (a χ²(2) value), `newOverGate`,
/// `provisional` and `metric`.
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
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<PoisonedConfigArg>) -> Result<PoisonedWebJs, JsError> {
        let c: PoisonedConfigJs = read(config.map(Into::into), "config")?;
        let d = PoisonedConfig::default();
        let config = PoisonedConfig {
            world: c.world(d.world),
            seed: c.seed.unwrap_or(d.seed),
            gate: c.gate.unwrap_or(d.gate),
            new_over_gate: c.new_over_gate.unwrap_or(d.new_over_gate),
            provisional: c.provisional.unwrap_or(d.provisional),
            use_log_det: c.metric.map_or(d.use_log_det, |m| m == Metric::Likelihood),
        };
        Ok(PoisonedWebJs { inner: labs::PoisonedWeb::new(config).map_err(slam_error)? })
    }

    /// Advances k frames and returns the lab after them, with every event of the k
    /// frames labelled by the truth.
    pub fn step(&mut self, k: u32) -> PoisonedSnapshotObject {
        to_js(&PoisonedSnapshotJs::from(&self.inner.step(k as usize))).into()
    }

    pub fn snapshot(&self) -> PoisonedSnapshotObject {
        to_js(&PoisonedSnapshotJs::from(&self.inner.snapshot())).into()
    }

    /// Per landmark slot: where it came from and whether it is a duplicate or false.
    pub fn landmarks(&self) -> LandmarkStatusArray {
        let v: Vec<LandmarkStatusJs> = self
            .inner
            .landmarks()
            .iter()
            .map(|l| LandmarkStatusJs {
                id: l.id,
                origin: l.origin.map(|b| b as u32),
                nearest_beacon: l.nearest_beacon.map(|b| b as u32),
                duplicate: l.duplicate,
                false_landmark: l.false_landmark,
                existence: l.existence,
            })
            .collect();
        to_js(&v).into()
    }

    /// The provisional list.
    pub fn candidates(&self) -> CandidateArray {
        let v: Vec<s::CandidateJs> = self.filter().candidates().iter().map(s::CandidateJs::from).collect();
        to_js(&v).into()
    }

    #[wasm_bindgen(js_name = truePose)]
    pub fn true_pose(&self) -> Vec<f64> {
        self.inner.world().true_pose().as_slice().to_vec()
    }

    pub fn world(&self) -> WorldObject {
        world_js(self.inner.world().config())
    }
}

filter_reads!(PoisonedWebJs, PoisonedWeb, "the lab's filter");
