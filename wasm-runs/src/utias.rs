//! `UtiasReplay`: the real-data run (UTIAS MRCLAM) replayed from its compact export, for
//! `<ekf-real-data>`. Conversions only: every number comes from
//! [`ekf_slam::utias::UtiasReplay`]. The shapes of the objects it returns are the `.d.ts`
//! interfaces `UtiasSnapshot` and `UtiasSummary` (in [`crate::types`]).

use wasm_bindgen::prelude::*;

use ekf_slam::utias::{self, Mode};
use ekf_slam_wasm_shared::convert::{error, to_js};
use ekf_slam_wasm_shared::shapes::{SnapshotJs, SummaryJs};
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
        to_js(&SummaryJs::from(&self.inner.summary())).into()
    }
}
