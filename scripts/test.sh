#!/usr/bin/env bash
# The whole test suite: installs what is missing, then runs every stage in scripts/test.d in order.
# Each stage is a script of its own, so it can also be run alone (bash scripts/test.d/20-cargo-test.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
start=$(date +%s)
for stage in scripts/test.d/*.sh; do
  printf '\n\033[1;32m==> %s\033[0m\n' "$stage"
  t0=$(date +%s)
  bash "$stage"
  printf '\033[1;32m<== %s (%ss)\033[0m\n' "$stage" "$(( $(date +%s) - t0 ))"
done
printf '\nall stages passed in %ss\n' "$(( $(date +%s) - start ))"
