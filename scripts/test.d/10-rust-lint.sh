#!/usr/bin/env bash
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo fmt --check
cargo clippy --all-targets -- -D warnings
# The wasm-bindgen layer (src/wasm) only compiles for wasm32: lint it there too.
cargo clippy --target wasm32-unknown-unknown --lib -- -D warnings
