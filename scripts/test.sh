#!/usr/bin/env bash
# Fresh machine to green suite: install dependencies, build, run every test with CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
ctest --test-dir "${TOGRASP_BUILD_DIR:-build}" --output-on-failure --parallel "$(nproc)" --timeout 600
# ThreadSanitizer on the worker pool and the dataset reader's prefetch thread (docs/testing.md;
# about 5 minutes on 2 cores). The ASan + UBSan half of scripts/sanitize.sh is too slow for CI.
scripts/sanitize.sh tsan
