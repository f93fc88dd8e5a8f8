#!/usr/bin/env bash
# Killed and resumed equals one run: grasps plan and stability label (per-object outputs, byte
# for byte; timings and summaries aside), and a trainer (togs train: the weights and the loss
# log byte for byte; LibTorch keys an optimizer's state by tensor addresses, so its file
# differs). Each run is killed with SIGKILL once it has written part of its outputs.
set -euo pipefail
tograsp=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
q="--log-level error --seed 3"
"$tograsp" $q objects generate --count 4 --out "$work/lib"

# What a run has written so far: .jsonl files under a folder, or lines of a file.
files_in() { find "$1" -name '*.jsonl' 2>/dev/null | wc -l || true; }
lines_of() { cat "$1" 2>/dev/null | wc -l || true; }
# kill_after AT COUNTER PATH CMD…: runs CMD in the background, kills it once `COUNTER PATH`
# reaches AT and prints the count left after the kill.
kill_after() {
  local at=$1 counter=$2 path=$3
  shift 3
  "$tograsp" $q "$@" >/dev/null &
  local pid=$!
  for _ in $(seq 1 1200); do
    (($($counter "$path") >= at)) && break
    kill -0 $pid 2>/dev/null || break
    sleep 0.05
  done
  kill -9 $pid 2>/dev/null || true
  wait $pid 2>/dev/null || true
  $counter "$path"
}
same() {  # same files, same bytes (settings aside: they record the run)
  diff -r -x 'settings*' -x '*.stats.json' -x 'summary*' -x '.*' "$1" "$2" || { echo "FAIL: $3: $1 and $2 differ"; exit 1; }
}

plan="grasps plan --lib $work/lib --per-object 2 --steps 400 --max-attempts 40"
"$tograsp" $q $plan --out "$work/g1"
n=$(kill_after 3 files_in "$work/g2" $plan --out "$work/g2")
"$tograsp" $q $plan --out "$work/g2" --resume
((n < 12)) || { echo "FAIL: grasps plan ended before the kill"; exit 1; }
same "$work/g1" "$work/g2" "grasps plan killed after $n objects"

cp -r "$work/lib" "$work/lib2"
label="stability label --per-object 6"
"$tograsp" $q $label --lib "$work/lib" >/dev/null
n2=$(kill_after 3 files_in "$work/lib2/stability" $label --lib "$work/lib2")
"$tograsp" $q $label --lib "$work/lib2" --resume >/dev/null
((n2 < 12)) || { echo "FAIL: stability label ended before the kill"; exit 1; }
same "$work/lib/stability" "$work/lib2/stability" "stability label killed after $n2 objects"

train="togs train --lib $work/lib --epochs 12 --batch 16 --grasps-per-object 4"
"$tograsp" $q $train --out "$work/t1" >/dev/null
n3=$(kill_after 3 lines_of "$work/t2/metrics.jsonl" $train --out "$work/t2")
((n3 < 12)) || { echo "FAIL: togs train ended before the kill"; exit 1; }
"$tograsp" $q $train --out "$work/t2" --resume >/dev/null
for f in tog.pt metrics.jsonl; do
  cmp "$work/t1/$f" "$work/t2/$f" || { echo "FAIL: togs train killed after $n3 epochs: $f"; exit 1; }
done

echo "ok: grasps plan killed after $n objects, stability label after $n2, togs train after"
echo "ok: $n3 epochs, then resumed: equal to uninterrupted runs byte for byte"
