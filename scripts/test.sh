#!/usr/bin/env bash
# Fresh machine to green suite: install dependencies, build, run every test with CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
ctest --test-dir "${TOGRASP_BUILD_DIR:-build}" --output-on-failure --parallel "$(nproc)" --timeout 600
# Then the sanitizers (docs/testing.md): ASan + UBSan on the CLI's bad-input harness, the fuzz
# corpora, test_core and 20 s of fuzzing per reader (seeded, so that a run repeats the last
# one's inputs); ThreadSanitizer on the worker pool and the dataset reader's prefetch thread.
TOGRASP_FUZZ_SEED=${TOGRASP_FUZZ_SEED:-1} scripts/sanitize.sh asan-ci tsan
