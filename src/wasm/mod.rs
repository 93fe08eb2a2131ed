//! The wasm-bindgen layer: converts types and errors, holds no estimation logic.
//!
//! JS sees camelCase classes and methods; matrices cross as row-major `Float64Array`s
//! (layouts in each method's docs, which land in the package's `.d.ts`); plain objects
//! (configs, features, events, snapshots) are the core types' own serde forms, typed by
//! the TypeScript interfaces in [`types`]. Every fallible call throws a JS `Error`
//! carrying the core's [`SlamError`](crate::SlamError) message and, like the core,
//! changes nothing when it does.
//!
//! | module | JS |
//! | --- | --- |
//! | [`slam`] | `EkfSlam`, and the exported state's JSON |
//! | [`labs`] | `LoopLab`, `NeesLab`, `ScalingMeter`, `PoisonedWeb` |
//! | [`sweeps`] | `SeedPool`, `LoopLengthSweep`, `GateSweep`, `ClutterSweep`, `FigureTable`, `defaultLoopSeed()`; `NeesLab.meanBand`, `NeesLab.runsForBandFraction` |
//! | [`utias`] | `UtiasReplay`, the real-data run |
//! | [`reads`] | the filter reads every one of those classes but `UtiasReplay` offers |
//! | [`config`], [`convert`] | the strict reader of JS objects, errors, conversions |
//! | [`types`] | the `.d.ts` interfaces |
//! | `bench` | the benchmark's exports, only with the `bench` feature (`scripts/bench.sh`); not in the npm package |

#[cfg(feature = "bench")]
pub mod bench;
pub mod config;
pub mod convert;
pub mod lab_config;
#[cfg(feature = "filter")]
pub mod labs;
#[cfg(feature = "filter")]
pub mod reads;
#[cfg(feature = "filter")]
pub mod slam;
#[cfg(feature = "runs")]
pub mod sweeps;
pub mod types;
#[cfg(feature = "runs")]
pub mod utias;

use wasm_bindgen::prelude::*;

#[cfg(feature = "filter")]
pub use slam::WasmEkfSlam;

/// Installs the panic hook once, when the module is instantiated, so that a Rust panic
/// (should one ever happen) is printed to the console with its message instead of a bare
/// `unreachable`.
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}
