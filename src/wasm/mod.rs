//! The wasm-bindgen layer: converts types and errors, holds no estimation logic.
//!
//! JS sees camelCase classes and methods; matrices cross as row-major `Float64Array`s
//! (layouts in each method's docs, which land in the package's `.d.ts`); plain objects
//! (configs, features, events, snapshots) are the core types' own serde forms, typed by
//! the TypeScript interfaces in [`types`]. Every fallible call throws a JS `Error`
//! carrying the core's [`SlamError`](crate::SlamError) message and, like the core,
//! changes nothing when it does.
//!
//! The bindings build as two modules, chosen by Cargo feature, so that a page fetches
//! only what it draws first: `filter` (the default; the npm package's main module) and
//! `runs` (its `ekf-slam/runs` module, `--no-default-features --features runs`, fetched
//! when a long run or the real-data replay is asked for). Both together make one module
//! with everything.
//!
//! | module | feature | JS |
//! | --- | --- | --- |
//! | [`slam`] | `filter` | `EkfSlam`, and the exported state's JSON |
//! | [`labs`] | `filter` | `LoopLab`, `NeesLab` (with `meanBand`, `runsForBandFraction`), `ScalingMeter`, `PoisonedWeb`, `defaultLoopSeed()`, `runDefaults()` |
//! | [`reads`] | `filter` | the filter reads every one of those classes offers |
//! | [`sweeps`] | `runs` | `SeedPool`, `LoopLengthSweep`, `GateSweep`, `ClutterSweep`, `FigureTable` |
//! | [`utias`] | `runs` | `UtiasReplay`, the real-data run |
//! | [`lab_config`] | both | the flat lab configs the labs and the runs read |
//! | [`config`], [`convert`] | both | the strict reader of JS objects, errors, conversions |
//! | [`types`] | both | the `.d.ts` interfaces (each module's own, and those they share) |
//! | `bench` | `bench` | the benchmark's exports (`scripts/bench.sh`); not in the npm package |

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
