#!/usr/bin/env bash
# Builds the npm package in pkg/: wasm-pack (release, --target web, wasm-opt from the npm
# `binaryen` package) once per binding crate — the main module (`wasm/`) into pkg/, the
# runs module (`wasm-runs/`) into pkg/runs/ —
# then the package metadata of pkg-template/package.json merged into the generated
# package.json and pkg-template/README.md as the package's README, then the
# widgets (web/src) into pkg/widgets/ (web/vite.widgets.config.ts).
#   bash scripts/build-pkg.sh              everything
#   bash scripts/build-pkg.sh --widgets    only the metadata and the widgets (pkg/ built before)
set -euo pipefail
cd "$(dirname "$0")/.."
only_widgets=false
[ "${1:-}" = "--widgets" ] && only_widgets=true

# Debian's binaryen is too old for current wasm-bindgen output; the npm one is not.
export PATH="$PWD/node_modules/.bin:$PATH"
if [ ! -x node_modules/.bin/wasm-opt ]; then
  echo "build-pkg: node_modules/.bin/wasm-opt is missing; run bash scripts/setup.sh" >&2
  exit 1
fi

if $only_widgets; then
  if [ ! -f pkg/ekf_slam_bg.wasm ] || [ ! -f pkg/runs/ekf_slam_runs_bg.wasm ]; then
    echo "build-pkg: pkg/ has not been built; run bash scripts/build-pkg.sh" >&2
    exit 1
  fi
else
log=$(mktemp)
runs=$(mktemp -d)
trap 'rm -rf "$log" "$runs"' EXIT
# wasm-pack skips wasm-opt with only a warning when it cannot find or run it: insist.
wasm_opt_ran() {
  grep -q "found wasm-opt at \"$PWD/node_modules/.bin/wasm-opt\"" "$log" \
    && grep -q "Optimizing wasm binaries with \`wasm-opt\`" "$log" \
    && ! grep -qi "wasm-opt.*\(not found\|failed\|error\)" "$log"
}
# The package's main module (the crate `ekf-slam-wasm`, wasm/): the filter and the labs.
wasm-pack build --release --target web --out-dir "$PWD/pkg" --out-name ekf_slam wasm 2>&1 | tee "$log"
wasm_opt_ran || { echo "build-pkg: wasm-pack did not run node_modules/.bin/wasm-opt" >&2; exit 1; }
# Its second module, pkg/runs/ (the crate `ekf-slam-runs`, wasm-runs/): the exercises'
# long runs and the real-data replay, which a page fetches only when one of them is asked
# for. Built apart and moved in, since wasm-pack writes a whole package (package.json,
# README) per build.
wasm-pack build --release --target web --out-dir "$runs" --out-name ekf_slam_runs wasm-runs 2>&1 | tee "$log"
wasm_opt_ran || { echo "build-pkg: wasm-pack did not run node_modules/.bin/wasm-opt (runs module)" >&2; exit 1; }
rm -rf pkg/runs
mkdir -p pkg/runs
cp "$runs"/ekf_slam_runs.js "$runs"/ekf_slam_runs.d.ts "$runs"/ekf_slam_runs_bg.wasm pkg/runs/
fi

node --input-type=module - <<'JS'
import { readFileSync, writeFileSync, copyFileSync } from 'node:fs';
const pkg = JSON.parse(readFileSync('pkg/package.json', 'utf8'));
const extra = JSON.parse(readFileSync('pkg-template/package.json', 'utf8'));
const merged = { ...pkg, ...extra };
// Keep what wasm-pack generated in `files` and add ours.
merged.files = [...new Set([...(pkg.files ?? []), ...(extra.files ?? [])])];
writeFileSync('pkg/package.json', JSON.stringify(merged, null, 2) + '\n');
copyFileSync('pkg-template/README.md', 'pkg/README.md');
JS

# The widgets, beside the package's module; they import it, they do not copy it.
vite build --config web/vite.widgets.config.ts --logLevel warn
test -f pkg/widgets/index.js

for wasm in pkg/ekf_slam_bg.wasm pkg/runs/ekf_slam_runs_bg.wasm; do
  printf 'build-pkg: %s is %d bytes (%d gzipped)\n' "$wasm" "$(wc -c <"$wasm")" "$(gzip -9c "$wasm" | wc -c)"
done
widgets=$(find pkg/widgets -path pkg/widgets/data -prune -o -type f -print)
printf 'build-pkg: pkg/widgets/ is %d files, %d bytes (%d gzipped), and data/ (%d bytes)\n' \
  "$(echo "$widgets" | wc -l)" "$(echo "$widgets" | xargs cat | wc -c)" \
  "$(echo "$widgets" | xargs cat | gzip -9c | wc -c)" "$(du -cb pkg/widgets/data | tail -1 | cut -f1)"
