#!/usr/bin/env bash
# Killed and resumed equals one run: objects generate, grasps plan, stability label and views
# (per-object outputs, byte for byte; timings and summaries aside), and every trainer (togs,
# togt, hops and seg train: the weights and the loss log byte for byte; LibTorch keys an
# optimizer's state by tensor addresses, so its file differs). Each run is killed with SIGKILL
# once it has written part of its outputs.
set -euo pipefail
tograsp=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
q="--log-level error --seed 3"

# What a run has written so far: .jsonl files under a folder, or lines of a file.
files_in() { find "$1" -name '*.jsonl' 2>/dev/null | wc -l || true; }
meshes_in() { find "$1" -name 'mesh.ply' 2>/dev/null | wc -l || true; }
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

# resumed NAME TOTAL COUNTER FLAG DIR1 DIR2 SUB CMD…: CMD FLAG DIR1 uninterrupted; CMD FLAG DIR2
# killed once COUNTER DIR2/SUB reaches 3 (of TOTAL), then resumed; DIR1/SUB and DIR2/SUB equal.
resumed() {
  local name=$1 total=$2 counter=$3 flag=$4 one=$5 two=$6 sub=$7
  shift 7
  "$tograsp" $q "$@" $flag "$one" >/dev/null
  local k
  k=$(kill_after 3 $counter "$two/$sub" "$@" $flag "$two")
  "$tograsp" $q "$@" $flag "$two" --resume >/dev/null
  ((k < total)) || { echo "FAIL: $name ended before the kill"; exit 1; }
  same "$one/$sub" "$two/$sub" "$name killed after $k objects"
  echo "$name:$k"
}
done_at=$(resumed "objects generate" 120 meshes_in --out "$work/big" "$work/big-k" . \
  objects generate --count 40)
"$tograsp" $q objects generate --count 4 --out "$work/lib"
done_at+=" $(resumed "grasps plan" 12 files_in --out "$work/g1" "$work/g2" . \
  grasps plan --lib "$work/lib" --per-object 2 --steps 400 --max-attempts 40)"
cp -r "$work/lib" "$work/lib2"
done_at+=" $(resumed "stability label" 12 files_in --lib "$work/lib" "$work/lib2" stability \
  stability label --per-object 6)"
cp -r "$work/lib" "$work/lib3"
done_at+=" $(resumed "stability views" 12 files_in --lib "$work/lib" "$work/lib3" stability-views \
  stability views --views 1 --per-view 4)"
# Labels kept without their views (a label file committed alone): --resume makes the views
# again, byte for byte, without a trial.
views=$(find "$work/lib/stability-views" -name 'view*' | sort)
sums=$(md5sum $views)
rm $views
"$tograsp" $q stability views --lib "$work/lib" --views 1 --per-view 4 --resume >/dev/null
[[ "$(md5sum $views)" == "$sums" ]] || { echo "FAIL: stability views --resume made other views"; exit 1; }
# TOG-S takes them beside the mesh labels.
"$tograsp" $q togs train --lib "$work/lib" --views --epochs 1 --batch 16 --out "$work/togs-views" \
  >/dev/null
[[ -f "$work/togs-views/tog.pt" ]] || { echo "FAIL: togs train --views wrote no model"; exit 1; }

# A trainer killed after some epochs and resumed: the weights and the loss log equal an
# uninterrupted run's. trained NAME WEIGHTS EPOCHS CMD…
trained() {
  local name=$1 weights=$2 epochs=$3
  shift 3
  "$tograsp" $q "$@" --out "$work/$name-1" >/dev/null
  local k
  k=$(kill_after 2 lines_of "$work/$name-2/metrics.jsonl" "$@" --out "$work/$name-2")
  ((k < epochs)) || { echo "FAIL: $name ended before the kill"; exit 1; }
  "$tograsp" $q "$@" --out "$work/$name-2" --resume >/dev/null
  for f in "$weights" metrics.jsonl; do
    cmp "$work/$name-1/$f" "$work/$name-2/$f" || { echo "FAIL: $name killed after $k epochs: $f"; exit 1; }
  done
  echo "$name:$k"
}
done_at+=" $(trained togs tog.pt 12 togs train --lib "$work/lib" --epochs 12 --batch 16 --grasps-per-object 4)"
for t in cut handover; do
  "$tograsp" $q grasps plan --lib "$work/lib" --task $t --per-object 1 --steps 400 --max-attempts 40 >/dev/null
done
# An object the planner found no grasp for (an empty file) is left out, not a crash.
: > "$work/lib/grasps/handover/bottle/bottle_0000.jsonl"
done_at+=" $(trained togt tog.pt 8 togt train --lib "$work/lib" --epochs 8 --batch 16 --grasps-per-object 4)"
"$tograsp" $q grasps plan --lib "$work/lib" --per-object 1 --steps 400 --max-attempts 40 --out "$work/gr" >/dev/null
"$tograsp" $q synth generate --lib "$work/lib" --grasps "$work/gr" --count 48 --image-size 32 \
  --crop-size 16 --out "$work/data"
done_at+=" $(trained hops last.pt 6 hops train --data "$work/data" --batch 8 --epochs 6)"
done_at+=" $(trained seg seg.pt 6 seg train --data "$work/data" --batch 8 --epochs 6 --size 32 --width 8)"

echo "ok: killed after (stage:objects or epochs) $done_at, then resumed: equal to uninterrupted runs"
