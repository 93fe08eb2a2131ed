#!/usr/bin/env bash
# The chapter's page and the package's widgets: the TypeScript type-checks against pkg/
# (stage 30), the widgets' tables (docs/widgets.md, the package README) are what the elements' definitions give, the
# widgets build into pkg/widgets/ and the page into web/dist/.
set -euo pipefail
cd "$(dirname "$0")/../.."
if ! bash scripts/pkg-current.sh; then
  echo "60-web-build: run stage 30 first: bash scripts/test.d/30-wasm-pack-build.sh" >&2
  exit 1
fi
export PATH="$PWD/node_modules/.bin:$PATH"
tsc -p web/tsconfig.json
node scripts/readme-attributes.mjs --check
bash scripts/build-pkg.sh --widgets
vite build --config web/vite.config.ts --logLevel warn
test -f web/dist/ekf-widgets.js
ls web/dist/assets/*.wasm >/dev/null
echo "web/dist built: $(du -sh web/dist | cut -f1)"
