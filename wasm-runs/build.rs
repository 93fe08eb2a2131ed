//! Writes this module's TypeScript declarations, generated from the Rust types
//! (`ekf_slam_wasm_shared::declarations`), to `$OUT_DIR/declarations.d.ts`, which
//! `src/types.rs` hands to wasm-bindgen for the module's `.d.ts`.
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR")).join("declarations.d.ts");
    std::fs::write(&out, ekf_slam_wasm_shared::declarations::runs_module()).expect("OUT_DIR is writable");
    println!("cargo:rerun-if-changed=build.rs");
}
