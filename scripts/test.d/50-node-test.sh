#!/usr/bin/env bash
# Node tests of the built package (stage 30 builds pkg/): the filter and the labs as a
# course page drives them, and `npm pack` installed offline into a scratch project.
set -euo pipefail
cd "$(dirname "$0")/../.."
node --test tests/node/
