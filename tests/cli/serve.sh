#!/usr/bin/env bash
# `tograsp serve` (shipped models): a simulated view answered as `tograsp grasp` answers it
# (the same grasps.json but for the timings), twice with the models loaded once, and gated;
# bad request lines each answered with "ok": false and a message, the service carrying on.
set -euo pipefail
tograsp=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
q="--log-level warn"
"$tograsp" $q objects generate --category knife --count 1 --out lib
id=$(ls lib/knife | head -1)
"$tograsp" $q view simulate --lib lib --id "$id" --yaw 20 --out view
v="--depth view/depth.png --rgb view/rgb.png --intrinsics view/intrinsics.yaml --task cut"
"$tograsp" $q grasp $v --out cli > /dev/null
"$tograsp" $q grasp $v --gated --out cli-gated > /dev/null
req() {  # req ID OUT [EXTRA JSON]
  printf '{"id": %s, "depth": "view/depth.png", "rgb": "view/rgb.png", ' "$1"
  printf '"intrinsics": "view/intrinsics.yaml", "task": "cut", "out": "%s"%s}\n' "$2" "${3:-}"
}
{
  req 1 s1
  echo 'not json'
  req 3 s3 ', "top": 0'
  req 4 s4 ', "frobnicate": true'
  echo '{"id": 5, "cloud": "missing.pcd", "task": "cut", "out": "s5"}'
  req 6 s6
  req 7 s7 ', "gated": true'
  req 8 s8 ', "gated": "yes"'
} | "$tograsp" --log-level info serve > replies.jsonl 2> serve.log
[[ $(grep -c "models loaded for knife / cut" serve.log) == 1 ]] ||
  { echo "the models were not loaded exactly once:"; cat serve.log; exit 1; }
python3 - <<'PY'
import json, sys
replies = [json.loads(l) for l in open("replies.jsonl")]
ok = [r for r in replies if r["ok"]]
assert [r.get("id") for r in replies] == [1, None, 3, 4, 5, 6, 7, 8], replies
assert [r["id"] for r in ok] == [1, 6, 7], replies
errors = {r.get("id"): r["error"] for r in replies if not r["ok"]}
assert errors[None] == "request: expected one JSON object per line", errors
assert errors[3].startswith("request: top: expected a number in [1, 1000]"), errors
assert errors[4].startswith("request: frobnicate: expected a key of"), errors
assert "missing.pcd" in errors[5], errors
assert errors[8] == "request: gated: expected true or false", errors
def strip(j):
    j.pop("seconds", None)
    return j
cli = strip(json.load(open("cli/grasps.json")))
for out in ("s1", "s6"):
    served = strip(json.load(open(out + "/grasps.json")))
    assert served == cli, f"{out}/grasps.json differs from tograsp grasp's"
assert ok[0]["grasps"] == cli["grasps"] and ok[0]["counts"] == cli["counts"]
# Gated: the CLI's answer, ranked by stability, the counts the same valid set's.
gated = strip(json.load(open("cli-gated/grasps.json")))
assert strip(json.load(open("s7/grasps.json"))) == gated
st = [g["stability"] for g in gated["grasps"]]
assert st == sorted(st, reverse=True) and gated["counts"] == cli["counts"], gated["grasps"]
assert [g["score"] for g in gated["grasps"]] == st
print(f"serve: {len(replies)} lines answered, {len(cli['grasps'])} grasps as tograsp grasp's, "
      f"{ok[0]['wall_seconds']:.2f} s then {ok[1]['wall_seconds']:.2f} s")
PY
for d in s3 s4 s5 s8; do [[ ! -e $d ]] || { echo "$d written for a refused request"; exit 1; }; done
