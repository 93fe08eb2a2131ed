#!/usr/bin/env bash
# The benchmark (not a test; `npm run bench`), each half in one process: natively, then the
# wasm build under Node and in headless Chromium — the project's observation update
# against the textbook dense form, a memory-bandwidth probe, the rank-8 arithmetic floor
# and its two JavaScript peers (bench/js/), prediction, birth and whole steps, for
# N in {10, 50, 100, 250, 500, 1000, 2000}, and at the N they name one frame's association
# (individual ML, JCBB), the covariance check and the update's correction forms — then cold
# loads of the built page (bench/page.mjs) and its long runs on 1 and on 2 workers
# (bench/long-runs.mjs). Writes bench-output/bench.json, its committed
# copy docs/bench.json, and regenerates the README's performance section.
#   bash scripts/bench.sh                 everything (ten minutes or more on 2 cores)
#   bash scripts/bench.sh --sizes 10,100  a quick partial run (docs/ and README untouched)
set -euo pipefail
cd "$(dirname "$0")/.."
# wasm-opt must be binaryen's npm build (Debian's is too old for current wasm-bindgen).
export PATH="$PWD/node_modules/.bin:$PATH"
sizes=()
if [ "${1:-}" = "--sizes" ]; then sizes=(--sizes "$2"); fi
mkdir -p bench-output
echo "[bench] native (cargo run --release --example bench_native)" >&2
cargo run --quiet --release --example bench_native -- --out bench-output/bench-native.json "${sizes[@]}"
echo "[bench] wasm (wasm-pack build --release --target web of the crate ekf-slam-bench, bench/)" >&2
# The benchmark's exports are a crate of their own (bench/src/lib.rs), which the npm
# package (scripts/build-pkg.sh) does not link. One module, --target web, serves Node
# (initSync) and the browser (init) alike.
wasm-pack --quiet build --release --target web --out-dir "$PWD/bench-output/pkg" --out-name ekf_slam_bench bench >&2
echo "[bench] wasm under Node" >&2
node bench/run.mjs "${sizes[@]}"
echo "[bench] wasm in headless Chromium" >&2
node bench/browser.mjs "${sizes[@]}"
echo "[bench] the page: pkg/ and web/dist as they are built now, then cold loads" >&2
if ! bash scripts/pkg-current.sh 2>/dev/null; then bash scripts/build-pkg.sh >&2; fi
vite build --config web/vite.config.ts --logLevel warn >&2
node bench/page.mjs
if [ ${#sizes[@]} -eq 0 ]; then
  echo "[bench] the page's long runs on 1 and on 2 workers" >&2
  node bench/long-runs.mjs
  node bench/merge.mjs --commit
  node scripts/readme-performance.mjs
else
  node bench/merge.mjs
fi
