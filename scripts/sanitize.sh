#!/usr/bin/env bash
# The suite under sanitizers (docs/testing.md; not yet part of scripts/test.sh):
#  1. clang with AddressSanitizer + UndefinedBehaviorSanitizer (and libFuzzer's coverage, so that
#     one build serves both): every unit test, the CLI harness and the fuzz corpora, then each
#     fuzz target for ${TOGRASP_FUZZ_SECONDS:-20} s (scripts/fuzz.sh).
#     asan-ci, the part of it CI runs: the same build of the CLI, the fuzz binaries and
#     test_core only; the fuzz corpora, every bad-input case of the CLI harness and test_core
#     under it, then each fuzz target for ${TOGRASP_FUZZ_SECONDS:-20} s, one per core.
#  2. ThreadSanitizer (gcc): the tests of the worker pool and of the dataset reader's prefetch
#     thread (test_core, test_dataset).
# Usage: scripts/sanitize.sh [asan|asan-ci] [tsan] (default asan tsan; scripts/test.sh runs
# asan-ci and tsan).
# Build trees: ${TOGRASP_BUILD_DIR:-build}-asan and -tsan (reconfigured, built incrementally).
set -euo pipefail
cd "$(dirname "$0")/.."
base=${TOGRASP_BUILD_DIR:-build}
jobs=$(nproc)
parts=${*:-asan tsan}
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
SECONDS=0

asan=$base-asan
configure_asan() {
  CC=clang CXX=clang++ cmake -S . -B "$asan" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DTOGRASP_SANITIZE=address,undefined -DTOGRASP_FUZZ=ON -DTOGRASP_BUILD_BENCH=OFF \
    -DTOGRASP_BUILD_PYTHON=OFF >/dev/null
}
asan_env=(env ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1)

if [[ " $parts " == *" asan "* ]]; then
configure_asan
cmake --build "$asan" --parallel "$jobs"
echo "sanitize: ASan + UBSan build ${SECONDS} s"
"${asan_env[@]}" ctest --test-dir "$asan" --output-on-failure --parallel "$jobs" --timeout 1800
echo "sanitize: ASan + UBSan suite done at ${SECONDS} s"
TOGRASP_FUZZ_BUILD_DIR=$asan scripts/fuzz.sh "${TOGRASP_FUZZ_SECONDS:-20}"
echo "sanitize: fuzzing done at ${SECONDS} s"
fi

if [[ " $parts " == *" asan-ci "* ]]; then
configure_asan
cmake --build "$asan" --parallel "$jobs" --target tograsp tograsp_cli tograsp_fuzz \
  tograsp_fuzz_replay test_core
echo "sanitize: ASan + UBSan build (CLI, fuzz binaries, test_core) ${SECONDS} s"
# The CLI's end-to-end scripts train and render at length: the Release suite runs them.
"${asan_env[@]}" ctest --test-dir "$asan" --output-on-failure --parallel "$jobs" --timeout 900 \
  -R '^(cli|fuzz)[.]' -E '^cli[.](reproducible|hops|shards|mine|resume|hands|serve|disk_full|train_models)$'
TOGRASP_DATA=${TOGRASP_DATA:-$PWD/../shared/data} "${asan_env[@]}" "$asan/tests/test_core" --gtest_brief=1
echo "sanitize: ASan + UBSan harness, corpora and test_core done at ${SECONDS} s"
# New findings are reported, not fatal: they are open work (docs/testing.md lists them) until
# fixed and committed to fuzz/corpus, whose replay above is fatal.
TOGRASP_FUZZ_JOBS=$jobs TOGRASP_FUZZ_BUILD_DIR=$asan scripts/fuzz.sh "${TOGRASP_FUZZ_SECONDS:-20}" ||
  echo "sanitize: FUZZING FOUND INPUTS TO FIX: fuzz-out/<target>/ (see docs/testing.md)"
echo "sanitize: fuzzing done at ${SECONDS} s"
fi

if [[ " $parts " == *" tsan "* ]]; then
tsan=$base-tsan
cmake -S . -B "$tsan" -G Ninja -DCMAKE_BUILD_TYPE=Release -DTOGRASP_SANITIZE=thread -DTOGRASP_BUILD_PYTHON=OFF \
  -DTOGRASP_BUILD_BENCH=OFF >/dev/null
cmake --build "$tsan" --parallel "$jobs" --target test_core test_dataset
for t in test_core test_dataset; do
  TOGRASP_DATA=${TOGRASP_DATA:-$PWD/../shared/data} \
    TSAN_OPTIONS="halt_on_error=1 suppressions=$PWD/tests/tsan.supp" \
    "$tsan/tests/$t" --gtest_brief=1
done
echo "sanitize: TSan done at ${SECONDS} s"
fi
