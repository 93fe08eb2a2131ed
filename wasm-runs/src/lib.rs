//! The npm package's runs module (`pkg/runs/ekf_slam_runs.js`, `ekf-slam/runs`): the
//! exercises' long runs, the figure table and the UTIAS replay for JavaScript, which a
//! page fetches only when one of them is asked for (the main module, the `ekf-slam-wasm`
//! crate, holds the filter and the labs). A binding layer: conversions and errors only.
//!
//! | module | JS |
//! | --- | --- |
//! | [`sweeps`] | `SeedPool`, `LoopLengthSweep`, `GateSweep`, `ClutterSweep`, `FigureTable` |
//! | [`utias`] | `UtiasReplay`, the real-data run |
//! | [`types`] | the `.d.ts` interfaces of this module's own objects |

#![warn(missing_docs)]

pub mod sweeps;
pub mod types;
pub mod utias;

use wasm_bindgen::prelude::*;

ekf_slam_wasm_shared::chi2_exports!();

/// Installs the panic hook once, when the module is instantiated, so that a Rust panic
/// (should one ever happen) is printed to the console with its message instead of a bare
/// `unreachable`.
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}
