#!/usr/bin/env bash
# Whether pkg/ is current: exits 0 when it is built and newer than everything it is made
# from (the core's and the binding crates' sources and manifests, and pkg-template/);
# otherwise prints why on stderr and exits 1. Used by scripts/start.sh (to
# rebuild) and by the test stages that need the package (to say what to run first).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f pkg/ekf_slam_bg.wasm ] || [ ! -f pkg/runs/ekf_slam_runs_bg.wasm ]; then
  echo "pkg/ has not been built" >&2
  exit 1
fi
# scripts/build-pkg.sh builds the main module first: it is the older of the two.
newer=$(find src wasm wasm-runs wasm-shared Cargo.toml Cargo.lock pkg-template -newer pkg/ekf_slam_bg.wasm -print -quit)
if [ -n "$newer" ]; then
  echo "pkg/ is older than $(echo "$newer" | head -1)" >&2
  exit 1
fi
