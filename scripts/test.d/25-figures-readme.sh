#!/usr/bin/env bash
# The README's generated sections must be current. The figures section must be what
# chapter_figures computes now: regenerate it with `node scripts/readme-figures.mjs` after
# a change that moves a figure (costs one release build of the example, ~1 min on 2 cores,
# and ~15 s of Monte Carlo). The performance section must be what docs/bench.json says
# (`npm run bench` rewrites both; `node scripts/readme-performance.mjs` only the section).
set -euo pipefail
cd "$(dirname "$0")/../.."
node scripts/readme-figures.mjs --check
node scripts/readme-performance.mjs --check
