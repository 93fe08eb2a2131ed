//! `UtiasReplay`: the real-data run (UTIAS MRCLAM) replayed from its compact export, for
//! `<ekf-real-data>`. Conversions only: every number comes from
//! [`ekf_slam::utias::UtiasReplay`]. The shapes of the objects it returns are the `.d.ts`
//! interfaces `UtiasSnapshot` and `UtiasSummary` (in [`crate::types`]).

use serde::Serialize;
use wasm_bindgen::prelude::*;

use ekf_slam::utias::{self, Mode, Subject};
use ekf_slam::Event;
use ekf_slam_wasm_shared::convert::{error, to_js};
use ekf_slam_wasm_shared::types::{UtiasSnapshotObject, UtiasSummaryObject};

fn mode(name: &str) -> Result<Mode, JsError> {
    match name {
        "known" => Ok(Mode::Known),
        "unknown" => Ok(Mode::Unknown),
        other => Err(error(format!("mode must be 'known' or 'unknown', got '{other}'"))),
    }
}

fn utias_error(e: utias::UtiasError) -> JsError {
    error(e.to_string())
}

/// A subject as JS sees it: its number, and whether it is another robot (real clutter).
#[derive(Serialize)]
struct SubjectJs {
    subject: u32,
    robot: bool,
}

fn subject(s: Subject) -> SubjectJs {
    match s {
        Subject::Landmark(n) => SubjectJs { subject: n, robot: false },
        Subject::Robot(n) => SubjectJs { subject: n, robot: true },
    }
}

#[derive(Serialize)]
struct LandmarkJs {
    id: u32,
    x: f64,
    y: f64,
    /// Σ_jj as (xx, xy, yy).
    covariance: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    identity: Option<SubjectJs>,
}

#[derive(Serialize)]
struct OutcomeJs {
    /// The reading's true subject (the truth, which the filter does not read in the
    /// unknown-correspondence mode).
    truth: SubjectJs,
    event: Event,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct SnapshotJs {
    t: f64,
    events_done: u32,
    done: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    true_pose: Option<[f64; 3]>,
    estimated_pose: [f64; 3],
    /// Σxx as (xx, xy, xθ, yy, yθ, θθ).
    pose_covariance: [f64; 6],
    dead_reckoning: [f64; 3],
    landmarks: Vec<LandmarkJs>,
    last_frame: Vec<OutcomeJs>,
}

impl From<&utias::Snapshot> for SnapshotJs {
    fn from(s: &utias::Snapshot) -> Self {
        SnapshotJs {
            t: s.t,
            events_done: s.events_done as u32,
            done: s.done,
            true_pose: s.true_pose,
            estimated_pose: s.estimated_pose,
            pose_covariance: s.pose_covariance,
            dead_reckoning: s.dead_reckoning,
            landmarks: s
                .landmarks
                .iter()
                .map(|l| LandmarkJs {
                    id: l.id,
                    x: l.x,
                    y: l.y,
                    covariance: l.covariance,
                    identity: l.identity.map(subject),
                })
                .collect(),
            last_frame: s.last_frame.iter().map(|o| OutcomeJs { truth: subject(o.subject), event: o.event }).collect(),
        }
    }
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct SummaryJs {
    mode: &'static str,
    instants: u32,
    frames: u32,
    pose_rmse_m: f64,
    dead_reckoning_rmse_m: f64,
    landmark_rmse_m: f64,
    landmarks_mapped: u32,
    landmarks_in_filter: u32,
    mean_nees: f64,
    nees_inside_fraction: f64,
    precision: f64,
    recall: f64,
    robot_landmarks_surviving: u32,
    duplicates: u32,
}

/// The UTIAS MRCLAM run replayed in the browser: construct it from the bytes of the
/// compact export (`web/public/data/utias-compact.json`) and a mode, `'known'`
/// (barcode → landmark) or `'unknown'` (barcodes hidden, the other robots left in as
/// clutter); `step(k)` consumes k events (command changes or camera frames).
#[wasm_bindgen(js_name = UtiasReplay)]
pub struct UtiasReplayJs {
    inner: utias::UtiasReplay,
}

#[wasm_bindgen(js_class = UtiasReplay)]
impl UtiasReplayJs {
    /// Throws on an export that does not parse or a mode that is neither name.
    #[wasm_bindgen(constructor)]
    pub fn new(bytes: &[u8], mode_name: &str) -> Result<UtiasReplayJs, JsError> {
        let m = mode(mode_name)?;
        Ok(UtiasReplayJs { inner: utias::UtiasReplay::from_bytes(bytes, m).map_err(utias_error)? })
    }

    /// Back to the start, in the same or the other mode.
    pub fn reset(&mut self, mode_name: &str) -> Result<(), JsError> {
        let m = mode(mode_name)?;
        self.inner.reset(m).map_err(utias_error)
    }

    /// Consumes up to k events and returns the state after them. Throws when the filter
    /// refuses an event (the replay then stops where it was).
    pub fn step(&mut self, k: u32) -> Result<UtiasSnapshotObject, JsError> {
        let s = self.inner.step(k as usize).map_err(utias_error)?;
        Ok(to_js(&SnapshotJs::from(&s)).into())
    }

    /// Consumes every event up to `t` seconds since the start and returns the state after
    /// them. Throws as `step` does.
    #[wasm_bindgen(js_name = runUntil)]
    pub fn run_until(&mut self, t: f64) -> Result<UtiasSnapshotObject, JsError> {
        let s = self.inner.run_until(t).map_err(utias_error)?;
        Ok(to_js(&SnapshotJs::from(&s)).into())
    }

    /// The current state, without consuming an event.
    pub fn snapshot(&self) -> UtiasSnapshotObject {
        to_js(&SnapshotJs::from(&self.inner.snapshot())).into()
    }

    /// 'known' or 'unknown'.
    #[wasm_bindgen(getter)]
    pub fn mode(&self) -> String {
        self.inner.mode().name().to_string()
    }

    /// Events in the whole run.
    #[wasm_bindgen(getter)]
    pub fn length(&self) -> u32 {
        self.inner.len() as u32
    }

    /// Events consumed so far.
    #[wasm_bindgen(getter, js_name = eventsDone)]
    pub fn events_done(&self) -> u32 {
        self.inner.events_done() as u32
    }

    /// The run's duration, s.
    #[wasm_bindgen(getter)]
    pub fn duration(&self) -> f64 {
        self.inner.duration()
    }

    /// Seconds since the start of the last event consumed.
    #[wasm_bindgen(getter)]
    pub fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Every event has been consumed.
    #[wasm_bindgen(getter)]
    pub fn done(&self) -> bool {
        self.inner.done()
    }

    /// The decimated motion-capture path, flat: [t, x, y, θ, …].
    #[wasm_bindgen(js_name = truthPath)]
    pub fn truth_path(&self) -> Vec<f64> {
        self.inner.truth_path()
    }

    /// The landmarks' surveyed positions, flat: [subject, x, y, …].
    #[wasm_bindgen(js_name = landmarkTruth)]
    pub fn landmark_truth(&self) -> Vec<f64> {
        self.inner.landmark_truth()
    }

    /// The scores so far against the ground truth.
    pub fn summary(&self) -> UtiasSummaryObject {
        let s = self.inner.summary();
        to_js(&SummaryJs {
            mode: s.mode.name(),
            instants: s.instants as u32,
            frames: s.frames as u32,
            pose_rmse_m: s.pose_rmse_m,
            dead_reckoning_rmse_m: s.dead_reckoning_rmse_m,
            landmark_rmse_m: s.landmark_rmse_m,
            landmarks_mapped: s.landmarks_mapped as u32,
            landmarks_in_filter: s.landmarks_in_filter as u32,
            mean_nees: s.mean_nees,
            nees_inside_fraction: s.nees_inside_fraction,
            precision: s.precision,
            recall: s.recall,
            robot_landmarks_surviving: s.robot_landmarks_surviving as u32,
            duplicates: s.duplicates as u32,
        })
        .into()
    }
}
