#!/usr/bin/env bash
# docs/performance.md must be what docs/bench.json says (`npm run bench`
# rewrites both; `node scripts/readme-performance.mjs` only the section). The figures
# section is checked by stage 20 (tests/figures_chapter.rs), from the same Monte Carlo
# that checks the figures' targets.
set -euo pipefail
cd "$(dirname "$0")/../.."
node scripts/readme-performance.mjs --check
