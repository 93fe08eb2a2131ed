#!/usr/bin/env bash
# The wasm-bindgen tests (tests/wasm_*.rs) on Node: the worked example, bad inputs, strict
# configs, the exact state round trip, view detachment, and native/wasm parity of the
# fixed-seed lab runs.
#
# This is what `wasm-pack test --node --release` runs, minus one thing: wasm-pack always
# builds *every* test target (`cargo build --tests`) for wasm32, and the native test
# files of the crate are not meant for wasm32 (they use proptest, the file system, …).
# So we call its second step ourselves: cargo test on our targets only, with the
# wasm-bindgen-test-runner that wasm-pack installed in stage 30 (version = Cargo.lock's
# wasm-bindgen).
set -euo pipefail
cd "$(dirname "$0")/../.."

ver=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
runner=""
for c in "${WASM_PACK_CACHE:-$HOME/.cache/.wasm-pack}"/*/wasm-bindgen-test-runner \
  "${WASM_PACK_CACHE:-$HOME/.cache/.wasm-pack}"/*/bin/wasm-bindgen-test-runner \
  "$(command -v wasm-bindgen-test-runner || true)"; do
  if [ -x "$c" ] && [ "$("$c" --version 2>/dev/null)" = "wasm-bindgen-test-runner $ver" ]; then
    runner=$c
    break
  fi
done
if [ -z "$runner" ]; then
  echo "40-wasm-pack-test: no wasm-bindgen-test-runner $ver found; run stage 30 (wasm-pack build) first" >&2
  exit 1
fi

tests=()
for f in tests/wasm_*.rs; do
  name=$(basename "$f" .rs)
  # The native half of the parity check runs in stage 20.
  [[ $name == *_native ]] || tests+=(--test "$name")
done
CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER="$runner" WASM_BINDGEN_TEST_ONLY_NODE=1 \
  cargo test --release --target wasm32-unknown-unknown "${tests[@]}"
