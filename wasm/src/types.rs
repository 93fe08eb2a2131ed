//! The TypeScript declarations of the plain objects this module's functions take and
//! return, generated from the Rust types by the build script (`build.rs`, through
//! `ekf_slam_wasm_shared::declarations`) and written into the module's `.d.ts`. The
//! opaque JS types that carry their names into the signatures are in
//! [`ekf_slam_wasm_shared::types`].

use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const DECLARATIONS: &str = include_str!(concat!(env!("OUT_DIR"), "/declarations.d.ts"));
