#!/usr/bin/env bash
# The four widgets in headless Chromium (Debian's, driven by playwright-core), against
# the production build from stage 60. Screenshots land in test-output/.
set -euo pipefail
cd "$(dirname "$0")/../.."
[ -f web/dist/ekf-widgets.js ] || bash scripts/test.d/60-web-build.sh
mkdir -p test-output
node --test --test-concurrency=1 tests/browser/
