//! What the package's two wasm modules share (`wasm/`, the main module, and `wasm-runs/`,
//! the runs module): conversions between JS values and the core's types, the errors,
//! the lab configs' JS forms and the `.d.ts` shapes both hold. Nothing here is a
//! `#[wasm_bindgen]` export: an export in this rlib would land in every module that links
//! it.
//!
//! | module | what |
//! | --- | --- |
//! | [`chapter`] | the χ² exports both modules define (`chi2_exports!`) |
//! | [`convert`] | the strict reader of JS objects, errors, conversions |
//! | [`mod@lab_config`] | the flat lab configs the labs and the runs read, and the JS clock |
//! | [`shapes`] | the plain objects the modules build (the world, the defaults, the covariance check, a figure row, the replay's) |
//! | [`shares`] | the share and merge classes of a long run split across workers (`share_classes!`), and their readers |
//! | `declarations` | (feature `typescript`) every shape's TypeScript declaration, for the modules' build scripts |
//! | [`types`] | the `.d.ts` interfaces both modules hold, and the opaque JS types that carry every shape's name |

#![warn(missing_docs)]

pub mod chapter;
pub mod convert;
#[cfg(feature = "typescript")]
pub mod declarations;
pub mod lab_config;
pub mod shapes;
pub mod shares;
pub mod types;

/// What the crate's macros name from the crate's callers.
#[doc(hidden)]
pub mod __private {
    pub use ekf_slam::filter::{NoiseConfig, SensorConfig};
    pub use ekf_slam::labs::WorldConfig;
}
