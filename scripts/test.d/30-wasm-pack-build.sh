#!/usr/bin/env bash
# Builds the npm package pkg/ (wasm-pack --release --target web, wasm-opt from the npm
# binaryen package, our package.json fields and README). The first run on a fresh machine
# also makes wasm-pack install wasm-bindgen-cli (about 2.5 minutes); stage 40 reuses it.
set -euo pipefail
cd "$(dirname "$0")/../.."
bash scripts/build-pkg.sh
