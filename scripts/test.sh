#!/usr/bin/env bash
# Fresh machine to green suite: install dependencies, build, run every test with CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
ctest --test-dir "${TOGRASP_BUILD_DIR:-build}" --output-on-failure --parallel "$(nproc)" --timeout 600
