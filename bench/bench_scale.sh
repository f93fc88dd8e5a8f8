#!/usr/bin/env bash
# Scale-out on this machine (docs/scale.md): synthetic samples per second with 1 process and
# with 2 shard processes, plus their merge; TOG-S, HOPS and segmentation training throughput
# with 1 process (all threads) and 2 ranks (one thread each). Prints a Markdown table.
# Usage: bench/bench_scale.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
tograsp=$(realpath "${1:-build}")/apps/tograsp/tograsp
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
q="--log-level warn"
cores=$(nproc)
now() { date +%s.%N; }
rate() { python3 -c "print(f'{$1 / ($3 - $2):.0f}')"; }
port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
"$tograsp" $q objects generate --count 4 --out lib
"$tograsp" $q grasps plan --lib lib --per-object 4
"$tograsp" $q stability label --lib lib --per-object 40 > /dev/null

echo "| stage | 1 process ($cores threads) | 2 processes (1 thread each) |"
echo "|---|---|---|"
count=600
s="synth generate --lib lib --grasps lib/grasps/realistic --count $count"
t0=$(now)
"$tograsp" $q $s --out one
t1=$(now)
"$tograsp" $q --threads 1 $s --shard 0/2 --out part0 &
pid=$!
"$tograsp" $q --threads 1 $s --shard 1/2 --out part1
wait $pid
t2=$(now)
"$tograsp" $q merge part0 part1 --out merged > /dev/null
t3=$(now)
echo "| synth generate, samples/s (2 shards, merge included) | $(rate $count "$t0" "$t1") |" \
  "$(rate $count "$t1" "$t3") (merge $(python3 -c "print(f'{$t3 - $t2:.1f}')") s) |"

# Training: samples/s of the epochs, from the log line each run ends with (rank 0's).
train() {  # train NAME "ARGS"
  local one two p
  one=$("$tograsp" --log-level info $2 --out "$1-one" 2>&1 | grep -o '[0-9.]* samples/s' | tail -1)
  p=$(port)
  "$tograsp" --log-level warn --threads 1 $2 --dist-world 2 --dist-rank 1 \
    --dist-store 127.0.0.1:$p --out "$1-rank1" &
  pid=$!
  two=$("$tograsp" --log-level info --threads 1 $2 --dist-world 2 --dist-rank 0 \
    --dist-store 127.0.0.1:$p --out "$1-two" 2>&1 | grep -o '[0-9.]* samples/s' | tail -1)
  wait $pid
  echo "| $1 train, samples/s | ${one% samples/s} | ${two% samples/s} |"
}
train togs "togs train --lib lib --epochs 2 --batch 64 --voxel-dropout 0"
train hops "hops train --data one --epochs 1 --batch 32"
train seg "seg train --data one --epochs 2 --batch 32"
