#!/usr/bin/env bash
# The wasm-bindgen tests on Node through `wasm-pack test --node`: the main module's crate
# (wasm/tests/*.rs): the worked example, bad inputs, strict configs, the exact state round
# trip, view detachment, and the wasm half of the lab-hash parity check (the native half is
# tests/lab_state_hashes.rs, stage 20). The core's tests (tests/*.rs) are native and run in
# stage 20.
set -euo pipefail
cd "$(dirname "$0")/../.."
PATH="$PWD/node_modules/.bin:$PATH" wasm-pack test --node --release wasm
