#!/usr/bin/env bash
# Installs what the project needs on a fresh machine. Idempotent: each step checks first.
#   bash scripts/setup.sh            everything (Rust target, wasm-pack, npm packages, mdBook, Chromium)
#   bash scripts/setup.sh web        all but mdBook and Chromium (what scripts/start.sh needs)
#   bash scripts/setup.sh rust       only the Rust side
# Outside the checkout it adds the rustup target wasm32-unknown-unknown, wasm-pack and
# mdBook (cargo install, ~/.cargo/bin) and, when /usr/bin/chromium is missing, Debian's chromium (apt);
# `npm ci` fills node_modules/ here and npm's cache (~/.npm). README.md, "Two commands",
# lists the rest (the tools' download caches).
set -euo pipefail
cd "$(dirname "$0")/.."
what="${1:-all}"

log() { printf '\033[1;34m[setup]\033[0m %s\n' "$*"; }

if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
  log "adding the wasm32-unknown-unknown target"
  rustup target add wasm32-unknown-unknown
fi
[ "$what" = rust ] && exit 0

if ! command -v wasm-pack >/dev/null 2>&1; then
  log "installing wasm-pack (cargo install, about 2 minutes)"
  cargo install wasm-pack --locked
fi

if [ ! -d node_modules ] || [ package.json -nt node_modules/.package-lock.json ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  log "installing npm packages"
  if [ -f package-lock.json ]; then npm ci --no-audit --no-fund; else npm install --no-audit --no-fund; fi
fi

# mdBook builds the example book the browser tests drive (tests/browser/hosts.test.mjs).
if [ "$what" != web ] && ! command -v mdbook >/dev/null 2>&1 && ! [ -x "$HOME/.cargo/bin/mdbook" ]; then
  log "installing mdBook (cargo install, about 4 minutes)"
  cargo install mdbook --locked --version 0.5.4
fi

if [ "$what" != web ] && ! [ -x /usr/bin/chromium ]; then
  log "installing Debian's chromium for the browser tests"
  export DEBIAN_FRONTEND=noninteractive
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq chromium >/dev/null
fi
log "ready"
