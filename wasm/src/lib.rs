//! The npm package's main wasm module (`pkg/ekf_slam.js`, `pkg/ekf_slam_bg.wasm`): the
//! filter and the chapter's four labs for JavaScript. A binding layer: it converts types
//! and errors and holds no estimation logic (that is the `ekf-slam` crate's).
//!
//! JS sees camelCase classes and methods; matrices cross as row-major `Float64Array`s
//! (layouts in each method's docs, which land in the package's `.d.ts`); plain objects
//! (configs, features, events, snapshots) are the core types' own serde forms, typed by
//! the TypeScript interfaces in [`types`] and [`ekf_slam_wasm_shared::types`]. Every
//! fallible call throws a JS `Error` carrying the core's
//! [`SlamError`](ekf_slam::SlamError) message and, like the core, changes nothing when it
//! does.
//!
//! The package's wasm comes as two modules, so that a page fetches only what it draws
//! first: this one, and the runs module (the `ekf-slam-runs` crate, `wasm-runs/`, built
//! into `pkg/runs/`), fetched when a long run or the real-data replay is asked for.
//!
//! | module | JS |
//! | --- | --- |
//! | [`slam`] | `EkfSlam`, and the exported state's JSON |
//! | [`labs`] | `LoopLab`, `NeesLab` (with `meanBand`, `runsForBandFraction`), `ScalingMeter`, `PoisonedWeb`, `defaultLoopSeed()`, `chapterNumbers()`, `runDefaults()` |
//! | [`reads`] | the filter reads every one of those classes offers |
//! | [`config`] | the filter's config from a JS object |
//! | [`types`] | the `.d.ts` interfaces of this module's own objects |

#![warn(missing_docs)]

pub mod config;
pub mod labs;
pub mod reads;
pub mod slam;
pub mod types;

use wasm_bindgen::prelude::*;

pub use slam::WasmEkfSlam;

ekf_slam_wasm_shared::chi2_exports!();

/// Installs the panic hook once, when the module is instantiated, so that a Rust panic
/// (should one ever happen) is printed to the console with its message instead of a bare
/// `unreachable`.
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}
