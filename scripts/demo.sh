#!/usr/bin/env bash
# Fresh machine to demo: install dependencies, build, run `tograsp demo` (report in demo-out/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
"${TOGRASP_BUILD_DIR:-build}/apps/tograsp/tograsp" demo --out "${TOGRASP_DEMO_OUT:-demo-out}" "$@"
