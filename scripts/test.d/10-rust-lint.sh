#!/usr/bin/env bash
# Formatting, clippy (the core natively, the binding crates for wasm32), the docs' links, no
# import cycle between a crate's modules, and that the repository is self-contained.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo fmt --all --check
# The core crate, natively (its tests, examples and the native benchmark), and with the
# TypeScript declarations the binding crates' build scripts render.
cargo clippy --all-targets -- -D warnings
cargo clippy --lib --features typescript -- -D warnings
cargo clippy -p ekf-slam-wasm-shared --lib --features typescript -- -D warnings
# The binding crates, for the target they are built for: the package's two modules, what
# they share, and the benchmark's exports (with their wasm tests).
cargo clippy --target wasm32-unknown-unknown --all-targets \
  -p ekf-slam-wasm -p ekf-slam-runs -p ekf-slam-wasm-shared -p ekf-slam-bench -- -D warnings
# The crate docs' links resolve (a renamed or moved item breaks them silently otherwise).
RUSTDOCFLAGS='-D warnings' cargo doc --no-deps --lib --quiet
RUSTDOCFLAGS='-D warnings' cargo doc --no-deps --lib --quiet --target wasm32-unknown-unknown \
  -p ekf-slam-wasm -p ekf-slam-runs -p ekf-slam-wasm-shared -p ekf-slam-bench

# No two modules of a crate import each other, directly or around a cycle.
for crate_src in src wasm/src wasm-runs/src wasm-shared/src bench/src; do
  node scripts/module-cycles.mjs "$crate_src"
done

# The core crate's package (what `cargo publish` would upload) holds the library, its
# README and licence, and nothing else: no data, screenshots, widgets, tests or bindings.
extra=$(cargo package --list --allow-dirty --quiet -p ekf-slam \
  | grep -vxE 'src/.*\.rs|README\.md|LICENSE|Cargo\.toml(\.orig)?|Cargo\.lock|\.cargo_vcs_info\.json' || true)
if [ -n "$extra" ]; then
  echo "10-rust-lint: the core crate's package holds more than the library, README and LICENSE:" >&2
  echo "$extra" >&2
  exit 1
fi

# A clone has no siblings: nothing may reach the `shared` folder that sits beside our own
# checkouts (data the project needs is committed, e.g. data/utias-mrclam/). The patterns
# are written so that this file does not match them itself.
if grep -rnI --exclude-dir=dist -e '\.\./shared' -e '/work/[s]hared' src wasm wasm-runs wasm-shared tests examples scripts bench web; then
  echo "10-rust-lint: the lines above read a 'shared' folder outside the repository; a clone has none." >&2
  echo "10-rust-lint: commit what they need inside the repository (data/ holds the UTIAS run) and point at that." >&2
  exit 1
fi
