#!/usr/bin/env bash
# scripts/train-models.sh at toy sizes, up to the segmentation (TOGRASP_UNTIL=seg): killed with
# SIGKILL (the script and its tograsp together) part way, run again, it skips the stages done,
# resumes the cut one and ends with the same data and models as one uninterrupted run (byte
# for byte; logs, timings, settings and optimizer states aside, records that name the run's
# folder compared with the folder's name replaced).
set -euo pipefail
tograsp=$1
script=$(dirname "$0")/../../scripts/train-models.sh
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export TOGRASP_BIN=$tograsp TOGRASP_UNTIL=seg TOGRASP_OBJECTS=4 TOGRASP_REALISTIC=1
export TOGRASP_TASK_GRASPS=1 TOGRASP_SYNTH=32 TOGRASP_ACTIVITY=12 TOGRASP_HOPS_EPOCHS=2
export TOGRASP_SEG_EPOCHS=2 TOGRASP_SEG_SYNTH=24 TOGRASP_SEG_LIMIT=24 TOGRASP_SEG_HANDOVER=1

"$script" "$work/one" > "$work/one.log"
grep -q "stopped after seg" "$work/one.log" || { echo "FAIL: no stop after seg"; cat "$work/one.log"; exit 1; }

# Killed while the task grasps are planned (the stage after the realistic grasps).
setsid "$script" "$work/two" > "$work/two-killed.log" 2>&1 &
pid=$!
for _ in $(seq 1 1200); do
  [[ -f $work/two/.done/grasps-realistic ]] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.05
done
sleep 1
kill -9 -- -$pid 2>/dev/null || true
wait $pid 2>/dev/null || true
[[ ! -f $work/two/.done/seg ]] || { echo "FAIL: the run ended before the kill"; exit 1; }
"$script" "$work/two" > "$work/two.log"
grep -q "objects: done earlier" "$work/two.log" || { echo "FAIL: a finished stage ran again"; exit 1; }
diff -r -x logs -x 'settings*' -x times.md -x '*.stats.json' -x 'summary*' -x '.*' -x parts \
  -x manifest.json -x '*.optimizer.pt' "$work/one" "$work/two" ||
  { echo "FAIL: the killed and resumed run differs"; exit 1; }
for f in $(cd "$work/one" && find . -name manifest.json); do
  diff <(sed "s#$work/one/#$work/two/#g" "$work/one/$f") "$work/two/$f" ||
    { echo "FAIL: $f differs"; exit 1; }
done
[[ -z $(find "$work/two" -name '*.tmp*') ]] || { echo "FAIL: temporary files left"; exit 1; }
echo "ok: train-models.sh killed in its grasps-task stage and run again: equal to one run"
