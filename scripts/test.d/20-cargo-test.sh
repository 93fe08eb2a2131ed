#!/usr/bin/env bash
# Native tests. The release profile keeps the Monte-Carlo figure tests within minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo test --release
