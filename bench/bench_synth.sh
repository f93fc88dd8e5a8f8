#!/usr/bin/env bash
# Synthetic samples per second on all cores at the default sizes (128 px X, 64 px crops; target
# >= 200/s on 2 cores) and the peak memory of the run. Usage: bench/bench_synth.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
tograsp=${1:-build}/apps/tograsp/tograsp
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
q="--log-level warn"
"$tograsp" $q objects generate --count 3 --out "$work/lib"
"$tograsp" $q grasps plan --lib "$work/lib" --per-object 4
count=2000
start=$(date +%s.%N)
"$tograsp" $q synth generate --lib "$work/lib" --grasps "$work/lib/grasps/realistic" --count $count \
  --out "$work/data" &
pid=$!
peak=0
while kill -0 $pid 2>/dev/null; do
  rss=$(awk '/VmHWM/ {print $2}' /proc/$pid/status 2>/dev/null || echo 0)
  [[ -n "$rss" && "$rss" -gt "$peak" ]] && peak=$rss
  sleep 0.05
done
wait $pid
end=$(date +%s.%N)
secs=$(echo "$end - $start" | bc)
echo "synth generate: $count samples in $secs s = $(echo "$count / $secs" | bc) samples/s on $(nproc) cores," \
     "peak RSS $((peak / 1024)) MiB, $(du -sm "$work/data" | cut -f1) MiB on disk"
