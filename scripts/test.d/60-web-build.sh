#!/usr/bin/env bash
# The chapter's page: pkg/ up to date, the TypeScript type-checks, the page builds.
set -euo pipefail
cd "$(dirname "$0")/../.."
export PATH="$PWD/node_modules/.bin:$PATH"
if [ ! -f pkg/ekf_slam_bg.wasm ] || [ -n "$(find src Cargo.toml Cargo.lock -newer pkg/ekf_slam_bg.wasm -print -quit)" ]; then
  if [ -f scripts/build-pkg.sh ]; then bash scripts/build-pkg.sh; else wasm-pack build --release --target web --out-dir pkg; fi
fi
tsc -p web/tsconfig.json
vite build --config web/vite.config.ts --logLevel warn
test -f web/dist/ekf-widgets.js
ls web/dist/assets/*.wasm >/dev/null
echo "web/dist built: $(du -sh web/dist | cut -f1)"
