#!/bin/bash
# analysis/contact_probe.py on a hand-made study: a bar between the pads decides "held" and TOG-S's
# score is noise, so the ranking with the pads' features finds the held candidate of every view
# and TOG-S's does not; a missing or malformed view file is refused with its name.
set -euo pipefail
script=$1/contact_probe.py
py=${2:-python3}  # one with numpy and scikit-learn (CMake's Python_EXECUTABLE)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/s/views"
"$py" - "$work/s" <<'PY'
import json, sys, numpy as np
out = sys.argv[1]
rng = np.random.default_rng(3)
# A bar 1 cm square and 10 cm long along y, points 1 mm apart on its two x faces.
y, z = np.meshgrid(np.arange(-0.05, 0.05, 0.001), np.arange(-0.005, 0.005, 0.001))
face = np.c_[np.full(y.size, 0.005), y.ravel(), z.ravel()]
points = np.r_[face, face * [-1, 1, 1]]
normals = np.r_[np.tile([1, 0, 0], (len(face), 1)), np.tile([-1, 0, 0], (len(face), 1))]
rows = []
for o in range(4):
    for v in range(3):
        np.savetxt(f"{out}/views/bar{o}_cut_{v}.xyz", np.c_[points, normals], fmt="%.5f")
        for k in range(20):
            held = k % 4 == 0  # the bar between the pads; else the gripper 3 cm above it
            T = np.eye(4)
            T[2, 3] = rng.uniform(-0.004, 0.004) if held else rng.uniform(0.03, 0.05)
            rows.append({"object": f"bar{o}", "source": "procedural", "category": "knife",
                         "task": "cut", "view": v, "task_score": 0.9, "truth_score": -1,
                         "stability": float(rng.uniform(0.05, 0.95)), "on_task": True,
                         "held": held, "T_object_gripper": T.ravel().tolist()})
open(f"{out}/candidates.jsonl", "w").write("".join(json.dumps(r) + "\n" for r in rows))
PY
out=$("$py" "$script" "$work/s")
row() { grep -F "| $1 |" <<< "$out" | head -1 | awk -F'|' '{gsub(/[ %]/, "", $5); print $5}'; }
pads=$(row "+ pads"); togs=$(row "TOG-S")
echo "top 1 held: TOG-S $togs %, with the pads $pads %"
[[ ${pads%.*} -eq 100 ]] || { echo "FAIL: the pads' ranking"; echo "$out"; exit 1; }
[[ ${togs%.*} -lt 100 ]] || { echo "FAIL: TOG-S's noise ranked perfectly"; echo "$out"; exit 1; }
grep -qF "| any on-task candidate held | | 100 % | 100.0 % | |" <<< "$out" ||
  { echo "FAIL: the sample's bound"; echo "$out"; exit 1; }
rm "$work/s/views/bar2_cut_1.xyz"
if "$py" "$script" "$work/s" 2> "$work/err"; then echo "FAIL: missing view accepted"; exit 1; fi
grep -q "bar2_cut_1.xyz" "$work/err" || { echo "FAIL: message"; cat "$work/err"; exit 1; }
printf '1 2 3\n' > "$work/s/views/bar2_cut_1.xyz"
if "$py" "$script" "$work/s" 2> "$work/err"; then echo "FAIL: 3 columns accepted"; exit 1; fi
grep -q "x y z nx ny nz" "$work/err" || { echo "FAIL: message"; cat "$work/err"; exit 1; }
echo "ok: the pads' features rank the held candidates first; bad view files refused"
