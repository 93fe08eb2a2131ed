#!/usr/bin/env bash
# The README's start command: builds pkg/ (if missing or older than the Rust sources),
# builds the chapter's page, and serves it on http://127.0.0.1:5173/ until Ctrl-C.
#   bash scripts/start.sh            build and serve the production build (vite preview)
#   bash scripts/start.sh --dev      serve with Vite's dev server instead (live reload)
#   PORT=8080 bash scripts/start.sh  another port
set -euo pipefail
cd "$(dirname "$0")/.."
port="${PORT:-5173}"
mode="${1:-}"

log() { printf '\033[1;34m[start]\033[0m %s\n' "$*"; }

# Installs whatever a fresh machine lacks for the web side (wasm target, wasm-pack, npm).
bash scripts/setup.sh web

export PATH="$PWD/node_modules/.bin:$PATH"   # wasm-opt from the npm binaryen package

# pkg/ is stale when any Rust source or the manifest is newer than the wasm binary.
stale() {
  [ ! -f pkg/ekf_slam_bg.wasm ] && return 0
  [ -n "$(find src Cargo.toml Cargo.lock -newer pkg/ekf_slam_bg.wasm -print -quit 2>/dev/null)" ]
}
if stale; then
  log "building pkg/ (wasm-pack, release)"
  if [ -f scripts/build-pkg.sh ]; then bash scripts/build-pkg.sh; else wasm-pack build --release --target web --out-dir pkg; fi
else
  log "pkg/ is up to date"
fi

if [ "$mode" = "--dev" ]; then
  log "dev server on http://127.0.0.1:${port}/"
  exec vite --config web/vite.config.ts --host 127.0.0.1 --port "$port" --strictPort
fi

log "building the page (web/dist)"
vite build --config web/vite.config.ts --logLevel warn
log "serving the chapter's page at  http://127.0.0.1:${port}/   (Ctrl-C to stop)"
exec vite preview --config web/vite.config.ts --host 127.0.0.1 --port "$port" --strictPort
