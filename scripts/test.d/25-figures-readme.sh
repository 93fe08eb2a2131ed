#!/usr/bin/env bash
# The README's figures section must be what chapter_figures computes now: regenerate it
# with `node scripts/readme-figures.mjs` after a change that moves a figure. Costs one
# release build of the example (~1 min on 2 cores) and ~15 s of Monte Carlo.
set -euo pipefail
cd "$(dirname "$0")/../.."
node scripts/readme-figures.mjs --check
