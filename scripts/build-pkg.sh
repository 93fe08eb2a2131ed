#!/usr/bin/env bash
# Builds the npm package in pkg/: wasm-pack (release, --target web, wasm-opt from the npm
# `binaryen` package), then the package metadata of pkg-template/package.json merged into
# the generated package.json and pkg-template/README.md as the package's README.
#   bash scripts/build-pkg.sh
set -euo pipefail
cd "$(dirname "$0")/.."

# Debian's binaryen is too old for current wasm-bindgen output; the npm one is not.
export PATH="$PWD/node_modules/.bin:$PATH"
if [ ! -x node_modules/.bin/wasm-opt ]; then
  echo "build-pkg: node_modules/.bin/wasm-opt is missing; run bash scripts/setup.sh" >&2
  exit 1
fi

log=$(mktemp)
trap 'rm -f "$log"' EXIT
wasm-pack build --release --target web --out-dir pkg 2>&1 | tee "$log"
# wasm-pack skips wasm-opt with only a warning when it cannot find or run it: insist.
if ! grep -q "found wasm-opt at \"$PWD/node_modules/.bin/wasm-opt\"" "$log" \
  || ! grep -q "Optimizing wasm binaries with \`wasm-opt\`" "$log" \
  || grep -qi "wasm-opt.*\(not found\|failed\|error\)" "$log"; then
  echo "build-pkg: wasm-pack did not run node_modules/.bin/wasm-opt" >&2
  exit 1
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

wasm=pkg/ekf_slam_bg.wasm
printf 'build-pkg: %s is %d bytes (%d gzipped)\n' "$wasm" "$(wc -c <"$wasm")" "$(gzip -9c "$wasm" | wc -c)"
