#!/usr/bin/env bash
# Fuzzes our readers with libFuzzer under AddressSanitizer + UndefinedBehaviorSanitizer (clang):
#   scripts/fuzz.sh [SECONDS] [TARGET...]   (default: 30 s each, every target of fuzz/)
# Builds ${TOGRASP_FUZZ_BUILD_DIR:-build-fuzz}; each target's corpus (fuzz-out/corpus/<target>)
# starts from fuzz/corpus/<target> and the files of its kind in ../shared/data. A finding
# (crash, sanitizer report, an exception other than InputError, > 5 s or > 256 MB for one
# input) leaves its input in fuzz-out/<target>/ and fails the script; commit it to
# fuzz/corpus/<target>/ with the fix, where CTest replays it. TOGRASP_FUZZ_JOBS targets run at
# a time (default 1; each is one process on one core). TOGRASP_FUZZ_SEED fixes libFuzzer's
# random seed (0, the default: a new one each run), so that a run repeats its inputs.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
shift || true
build=${TOGRASP_FUZZ_BUILD_DIR:-build-fuzz}
out=${TOGRASP_FUZZ_OUT:-fuzz-out}
data=${TOGRASP_DATA:-../shared/data}
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DTOGRASP_FUZZ=ON -DTOGRASP_SANITIZE=address,undefined -DTOGRASP_BUILD_BENCH=OFF \
  -DTOGRASP_BUILD_PYTHON=OFF >/dev/null
cmake --build "$build" --parallel "$(nproc)" --target tograsp_fuzz >&2
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=($(ls fuzz/corpus))
seeds() {  # the shared data's files for a target
  [ -d "$data" ] || return 0
  case $1 in
    pcd) find "$data" -name '*.pcd' -size -2M ;;
    obj) find "$data" -name '*.obj' -size -2M ;;
    png) find "$data" -name '*.png' -size -2M ;;
    urdf) find "$data" -name '*.urdf' ;;
    graspit_hand) find "$data/graspit" -name '*.xml' -size -200k ;;
  esac
}
# fuzz_one TARGET: runs it, writes its table row to $out/TARGET.row; fails on a finding.
fuzz_one() {
  local t=$1 corpus=$out/corpus/$1
  mkdir -p "$corpus" "$out/$t"
  cp -n fuzz/corpus/$t/* "$corpus"/
  seeds "$t" | while read -r f; do cp -n "$f" "$corpus/"; done
  local log=$out/$t.log stamp=$out/$t/.start status=0
  touch "$stamp"
  ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=1 TOGRASP_FUZZ_TARGET=$t \
    "$build/fuzz/tograsp_fuzz" "$corpus" -max_total_time="$seconds" -max_len=65536 -timeout=5 \
    -rss_limit_mb=2048 -malloc_limit_mb=256 -artifact_prefix="$out/$t/" -print_final_stats=1 \
    -seed="${TOGRASP_FUZZ_SEED:-0}" \
    >"$log" 2>&1 || status=$?
  local runs findings
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  findings=$(find "$out/$t" -type f -newer "$stamp" | wc -l)
  printf '| %s | %s | %s | %s | %s | %s |\n' "$t" "$seconds" "$runs" \
    "$(( runs / (seconds > 0 ? seconds : 1) ))" "$(ls "$corpus" | wc -l)" "$findings" > "$out/$t.row"
  [ "$status" -eq 0 ] || { echo "$t: exit $status, see $log" >&2; return 1; }
}
failed=0
for t in "${targets[@]}"; do
  while (( $(jobs -rp | wc -l) >= ${TOGRASP_FUZZ_JOBS:-1} )); do wait -n || failed=1; done
  fuzz_one "$t" &
done
while (( $(jobs -rp | wc -l) > 0 )); do wait -n || failed=1; done
printf '| target | seconds | executions | per second | corpus | findings |\n|---|---|---|---|---|---|\n'
for t in "${targets[@]}"; do cat "$out/$t.row"; done
exit $failed
