#!/usr/bin/env bash
# The wasm-bindgen tests (tests/wasm_*.rs) on Node through `wasm-pack test --node`: the
# worked example, bad inputs, strict configs, the exact state round trip, view
# detachment, and native/wasm parity of the fixed-seed lab runs.
#
# wasm-pack builds every test target for wasm32; the native test files carry
# `#![cfg(not(target_arch = "wasm32"))]` and compile to nothing there. Only the wasm
# targets are run (the native half of the parity check runs in stage 20).
set -euo pipefail
cd "$(dirname "$0")/../.."

tests=()
for f in tests/*.rs; do
  name=$(basename "$f" .rs)
  if grep -q 'wasm_bindgen_test' "$f" && ! grep -q 'cfg(not(target_arch = "wasm32"))' "$f"; then
    tests+=(--test "$name")
  elif ! grep -q 'cfg(not(target_arch = "wasm32"))' "$f"; then
    echo "40-wasm-pack-test: $f is neither a wasm test nor marked native-only (#![cfg(not(target_arch = \"wasm32\"))])" >&2
    exit 1
  fi
done
PATH="$PWD/node_modules/.bin:$PATH" wasm-pack test --node --release -- "${tests[@]}"
