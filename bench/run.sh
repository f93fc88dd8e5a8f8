#!/usr/bin/env bash
# Runs every benchmark and prints its figures. Usage: bench/run.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
tograsp=$build/apps/tograsp/tograsp

echo "## Objects: voxelisation and generation (1 thread)"
"$build/bench/bench_objects" --benchmark_counters_tabular=true

echo
echo "## Objects: 'tograsp objects generate --count 100' per category, written to disk (1 thread)"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
start=$(date +%s.%N)
"$tograsp" --threads 1 --log-level warn objects generate --count 100 --out "$out/lib"
end=$(date +%s.%N)
echo "300 objects (mesh + parts + 50^3 voxels + metadata): $(echo "$end - $start" | bc) s"

echo
echo "## Human grasps and hand IK (1 thread)"
"$build/bench/bench_grasps" --benchmark_counters_tabular=true

echo
echo "## Rendering (Embree)"
"$build/bench/bench_render" --benchmark_counters_tabular=true

echo
echo "## Synthetic samples (all cores)"
bench/bench_synth.sh "$build"

echo
echo "## HOPS network (2 threads)"
"$build/bench/bench_hops" --benchmark_counters_tabular=true

echo
echo "## LibTorch sgemm"
"$build/bench/bench_blas" --benchmark_counters_tabular=true

echo
echo "## Real-image hands: MediaPipe Hands through the TFLite loader (2 threads; target <= 60 ms)"
"$build/bench/bench_hands" --benchmark_counters_tabular=true

echo
echo "## Mining (all cores)"
bench/bench_mine.sh "$build"

echo
echo "## Stability labels: MuJoCo lift trials (1 thread)"
"$build/bench/bench_sim" --benchmark_counters_tabular=true

echo
echo "## TOG-T scoring with a cached grid encoding (2 threads)"
"$build/bench/bench_tog" --benchmark_counters_tabular=true

echo
echo "## Robot side: one 640 x 480 view to ranked grasps, seconds per stage (2 threads)"
"$build/bench/bench_robot" --benchmark_counters_tabular=true

echo
echo "## Robot side from Python: the binding's overhead over the C++ stages"
PYTHONPATH=$build/python /usr/bin/python3 bench/bench_python.py

echo
echo "## Robot side: whole processes on the real clouds, wall and peak memory"
bench/bench_clouds.sh "$build"

echo
echo "## Scale-out: 1 process against 2 shards / 2 ranks"
bench/bench_scale.sh "$build"
