//! The wasm-bindgen layer: converts types and errors, holds no estimation logic.
