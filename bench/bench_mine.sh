#!/usr/bin/env bash
# Mining throughput end to end (read, segment, HOPS, depth settling, g; target >= 50 images/s
# on 2 cores) at the default sizes (128 px images, 64 px crops), with every image taken the
# whole way (no probability or distance rejection), and the per-stage split the run logs.
# Untrained weights: speed does not depend on them. Usage: bench/bench_mine.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
tograsp=${1:-build}/apps/tograsp/tograsp
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
[[ -n "${KEEP:-}" ]] && trap - EXIT && echo "work: $work"
q="--log-level warn"
"$tograsp" $q objects generate --count 3 --out "$work/lib"
"$tograsp" $q grasps plan --lib "$work/lib" --per-object 2
for t in pour cut stir handover; do
  "$tograsp" $q grasps plan --lib "$work/lib" --task $t --split test --per-object 2
done
"$tograsp" $q synth generate --lib "$work/lib" --grasps "$work/lib/grasps/realistic" --count 2000 \
  --out "$work/data"
count=1024
"$tograsp" $q synth generate --lib "$work/lib" --grasps "$work/lib/grasps" --activity \
  --count $count --out "$work/act"
mkdir -p "$work/models"
"$tograsp" $q hops train --data "$work/data" --epochs 1 --out "$work/models/hops"
"$tograsp" $q seg train --data "$work/data" --epochs 2 --out "$work/models/seg"
ln -s "$work/lib" "$work/models/library"
start=$(date +%s.%N)
"$tograsp" mine --images "$work/act" --labels "$work/act/labels.txt" --models "$work/models" \
  --out "$work/mined" --min-probability 0 --max-offset 100 2>&1 | grep -E "per image|mined," | sed "s/.*mine: //"
end=$(date +%s.%N)
secs=$(echo "$end - $start" | bc)
echo "mine: $count images in $secs s = $(echo "$count / $secs" | bc) images/s on $(nproc) cores" \
     "(model loading included)"
