#!/usr/bin/env bash
# The regression set of real clouds (issue "The robot side on clouds nobody tuned for"): each
# cloud of ../shared/data through `tograsp grasp --cluster` with the shipped models, no --roi.
# Checked per cloud: the object's point count (within 15 %), whether a table was found, the
# object's centroid (within 3 cm, camera frame), and that the best grasp's TCP lies on the
# object (within half its visible extent of the centroid, plus 2 cm). Exit 77 (skip) without
# the shared data.
set -euo pipefail
tograsp=$1 data=$2
[[ -d $data/pcd && -d $data/pcd-gpd ]] || { echo "no $data/pcd, $data/pcd-gpd"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# cloud | object points | table | centroid x y z (m) | valid grasps expected (1: some, 0: any
# count) | gripper (empty: the Franka Hand). The mugs: TOG-T marks the body for pour, and the
# body, as wide as the Franka Hand's opening, has no stable grasp; only the rim is stable
# (docs/robot.md). The Clorox scene: the bleach bottle, not the larger milk carton, is the
# cluster most like a bottle; its body is too wide for the Franka Hand, not for the Robotiq.
repo=$(cd "$(dirname "$0")/../.." && pwd)
cases=(
  "pcd/milk_cartoon_all_small_clorox.pcd|12470|true|0.168 -0.079 0.693|0|"
  "pcd/milk_cartoon_all_small_clorox.pcd|12470|true|0.168 -0.079 0.693|1|$repo/configs/gripper-robotiq-2f-140.yaml"
  "pcd/table_scene_mug_stereo_textured.pcd|16280|true|0.063 0.067 0.756|0|"
  "pcd-gpd/table_mug.pcd|12245|true|0.063 0.067 0.755|0|"
  "pcd-gpd/krylon.pcd|1447|false|0.000 0.001 0.443|1|"
)
for row in "${cases[@]}"; do
  IFS='|' read -r cloud points table centroid grasps gripper <<< "$row"
  name=$(basename "$cloud" .pcd)${gripper:+-$(basename "$gripper" .yaml)}
  "$tograsp" --log-level warn grasp --cloud "$data/$cloud" --task pour --cluster --out "$work/$name" \
    ${gripper:+--gripper "$gripper"} > /dev/null
  python3 - "$work/$name/grasps.json" "$name" "$points" "$table" "$centroid" "$grasps" <<'EOF'
import json, math, sys
path, name, points, table, centroid, grasps = sys.argv[1:]
j = json.load(open(path))
fail = []
if abs(j["object_points"] - int(points)) > 0.15 * int(points):
    fail.append(f"{j['object_points']} object points, expected {points} +- 15 %")
if j["table"] != (table == "true"):
    fail.append(f"table {j['table']}, expected {table}")
c = [row[3] for row in j["T_camera_object"][:3]]
want = [float(v) for v in centroid.split()]
if math.dist(c, want) > 0.03:
    fail.append(f"centroid {c}, expected {want} within 3 cm")
if grasps == "1":
    if not j["grasps"]:
        fail.append("no grasp, expected at least one")
    else:
        tcp = [row[3] for row in j["grasps"][0]["T_camera_gripper"][:3]]
        reach = 0.5 * math.hypot(*j["visible_extent_object"]) + 0.02
        if math.dist(tcp, c) > reach:
            fail.append(f"best TCP {tcp} {math.dist(tcp, c):.3f} m from the centroid (> {reach:.3f})")
if fail:
    sys.exit(f"{name}: " + "; ".join(fail))
print(f"{name}: {j['object_points']} object points, table {j['table']}, "
      f"{len(j['grasps'])} grasps: as expected")
EOF
done
