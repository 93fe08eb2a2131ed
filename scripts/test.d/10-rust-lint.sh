#!/usr/bin/env bash
# Formatting, clippy (native and wasm32), the docs' links, and that the repository is self-contained.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo fmt --check
cargo clippy --all-targets -- -D warnings
# The wasm-bindgen layer (src/wasm) only compiles for wasm32: lint it there too.
# The wasm bindings as the package's two modules are built (scripts/build-pkg.sh).
cargo clippy --target wasm32-unknown-unknown --lib -- -D warnings
cargo clippy --target wasm32-unknown-unknown --lib --no-default-features --features runs -- -D warnings
# The crate docs' links resolve (a renamed or moved item breaks them silently otherwise).
RUSTDOCFLAGS='-D warnings' cargo doc --no-deps --lib --quiet

# A clone has no siblings: nothing may reach the `shared` folder that sits beside our own
# checkouts (data the project needs is committed, e.g. data/utias-mrclam/). The patterns
# are written so that this file does not match them itself.
if grep -rnI --exclude-dir=dist -e '\.\./shared' -e '/work/[s]hared' src tests examples scripts bench web; then
  echo "10-rust-lint: the lines above read a 'shared' folder outside the repository; a clone has none." >&2
  echo "10-rust-lint: commit what they need inside the repository (data/ holds the UTIAS run) and point at that." >&2
  exit 1
fi
