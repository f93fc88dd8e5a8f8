#!/usr/bin/env bash
# The robot side as a whole process on the real clouds of ../shared/data (`tograsp grasp
# --cluster`, the shipped models, no --roi): wall time and peak resident memory per run (median
# of 3), beside the in-process per-stage split the run logs; `tograsp --help` (the launcher
# alone) and `tograsp hand info` (the start-up every command pays). Targets (issue "The robot
# side on clouds nobody tuned for"): whole process <= 0.5 s and <= 200 MB per view; --help
# <= 0.1 s and <= 50 MB.
# Usage: bench/bench_clouds.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
tograsp=$(realpath "${1:-build}/apps/tograsp/tograsp")
data=${TOGRASP_DATA:-../shared/data}
[[ -d $data/pcd && -d $data/pcd-gpd ]] || { echo "no $data/pcd, $data/pcd-gpd: skipped"; exit 0; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# median of the 3 runs' "wall KB" lines
median() { sort -n -k1 | sed -n 2p; }
measure() {  # measure OUT ARGS...: 3 runs, prints "wall_s peak_MB" of the median run
  local out=$1
  shift
  for i in 1 2 3; do
    /usr/bin/time -f "%e %M" -o "$work/t" "$tograsp" "$@" > "$out" 2>&1 || true
    cat "$work/t"
  done | median | awk '{printf "%.2f %.0f", $1, $2 / 1024}'
}

clouds=(pcd/milk_cartoon_all_small_clorox.pcd pcd/table_scene_mug_stereo_textured.pcd
  pcd-gpd/table_mug.pcd pcd-gpd/krylon.pcd)
read -r w m <<< "$(measure "$work/help.log" --help)"
echo "| command | wall (s) | peak memory (MB) | in-process stages (s) | object points | valid grasps |"
echo "|---|---|---|---|---|---|"
echo "| \`tograsp --help\` (the launcher alone) | $w | $m | | | |"
# The floor of every command: tograsp-cli's libraries (LibTorch alone: about 0.6 s, 150 MB).
read -r w m <<< "$(measure "$work/info.log" hand info)"
echo "| \`tograsp hand info\` (loads every library, does nothing) | $w | $m | | | |"
for cloud in "${clouds[@]}"; do
  name=$(basename "$cloud" .pcd)
  read -r w m <<< "$(measure "$work/$name.log" grasp --cloud "$data/$cloud" --task pour --cluster \
    --out "$work/$name")"
  stages=$(grep -o "[0-9.]* s per view" "$work/$name.log" | cut -d' ' -f1)
  points=$(grep -o '"object_points": [0-9]*' "$work/$name/grasps.json" | cut -d' ' -f2)
  valid=$(grep -o '"valid": [0-9]*' "$work/$name/grasps.json" | cut -d' ' -f2)
  echo "| $name | $w | $m | $stages | $points | $valid |"
done

# The same four views through one `tograsp serve` process, twice: the first round loads the
# models, the second is what a robot asking again and again pays per view.
echo
echo "| \`tograsp serve\`, per view | first round (s) | second round (s) |"
echo "|---|---|---|"
for round in 1 2; do
  for cloud in "${clouds[@]}"; do
    name=$(basename "$cloud" .pcd)
    printf '{"id": "%s", "cloud": "%s", "task": "pour", "cluster": true, "out": "%s"}\n' \
      "$name" "$data/$cloud" "$work/serve-$round-$name"
  done
done | "$tograsp" --log-level error serve > "$work/replies.jsonl"
python3 - "$work/replies.jsonl" <<'PY'
import json, sys
replies = [json.loads(l) for l in open(sys.argv[1])]
half = len(replies) // 2
for a, b in zip(replies[:half], replies[half:]):
    print(f"| {a['id']} | {a['wall_seconds']:.3f} | {b['wall_seconds']:.3f} |")
second = [r["wall_seconds"] for r in replies[half:]]
print(f"\nSecond round: {len(second) / sum(second):.1f} views/s")
PY
