#!/usr/bin/env bash
# Mining end to end on a tiny activity set: every labelled image gets a record, a blank image
# is rejected for having no hand, refusal without --resume, two shards = one run, and a run
# killed part way then resumed writes the same outputs as one uninterrupted run.
set -euo pipefail
tograsp=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
q="--log-level warn --seed 5 --threads 2"
"$tograsp" $q objects generate --count 2 --out "$work/lib"
"$tograsp" $q grasps plan --lib "$work/lib" --per-object 2
for t in pour cut stir handover; do
  "$tograsp" $q grasps plan --lib "$work/lib" --task "$t" --split test --per-object 2
done
s="--image-size 32 --crop-size 16"
"$tograsp" $q synth generate --lib "$work/lib" --grasps "$work/lib/grasps/realistic" --count 96 \
  $s --out "$work/data"
"$tograsp" $q synth generate --lib "$work/lib" --grasps "$work/lib/grasps" --activity --count 40 \
  $s --out "$work/act"
mkdir -p "$work/models"
"$tograsp" $q hops train --data "$work/data" --batch 16 --epochs 1 --out "$work/models/hops"
"$tograsp" $q seg train --data "$work/data" --batch 16 --epochs 4 --size 32 --width 8 \
  --out "$work/models/seg"
ln -s "$work/lib" "$work/models/library"
python3 - "$work/act/blank.png" <<'P'
import struct, sys, zlib
def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d))
rows = b''.join(b'\0' + b'\xff' * 32 * 3 for _ in range(32))
open(sys.argv[1], 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', 32, 32, 8, 2, 0, 0, 0))
                              + chunk(b'IDAT', zlib.compress(rows)) + chunk(b'IEND', b''))
P
head -c 64 /dev/urandom > "$work/act/corrupt.png"
cp "$work/act/labels.txt" "$work/labels.txt"
printf 'blank.png 0 pour\ncorrupt.png 0 cut\n' >> "$work/labels.txt"
lines=$(grep -c . "$work/labels.txt")

m="mine --images $work/act --labels $work/labels.txt --models $work/models --fov 50 --chunk 3"
"$tograsp" $q $m --out "$work/one" --truth "$work/act/ground_truth.jsonl" > /dev/null
python3 - "$work/one" "$lines" <<'P'
import glob, json, sys
out, lines = sys.argv[1], int(sys.argv[2])
mined = [json.loads(l) for f in glob.glob(out + "/grasps/*/*.jsonl") for l in open(f)]
rejected = [json.loads(l) for l in open(out + "/rejected.jsonl")]
images = sorted(r["image"] for r in mined + rejected)
assert len(images) == lines == len(set(images)), (len(images), lines)
blank = [r for r in rejected if r["image"] == "blank.png"]
assert blank and blank[0]["rejection"] == "no_hand", blank
corrupt = [r for r in rejected if r["image"] == "corrupt.png"]
assert corrupt and corrupt[0]["rejection"] == "unreadable", corrupt
for r in rejected:
    assert r["reason"] and r["rejection"] in (
        "unreadable", "no_hand", "no_object", "task_mismatch", "low_probability",
        "far_from_object"), r
for r in mined:
    g = r["grasp"]
    assert abs(sum(x * x for x in g["normal"]) - 1) < 1e-6 and abs(g["offset"]) <= 0.05, r
    assert r["mesh_id"].startswith(r["category"] + "_") and 0 < r["confidence"] <= 1, r
P
grep -q "| all | all | 40 |" "$work/one/eval.md" || { echo "FAIL: no evaluation row"; exit 1; }
grep -q "no_hand" "$work/one/summary.md" || { echo "FAIL: no reasons in the summary"; exit 1; }
if "$tograsp" $q $m --out "$work/one" 2> /dev/null; then
  echo "FAIL: existing chunks were overwritten without --resume"; exit 1
fi

same() {  # the outputs of two runs, byte for byte
  for f in rejected.jsonl summary.md $(cd "$work/one" && ls grasps/*/*.jsonl); do
    cmp -s "$work/one/$f" "$1/$f" || { echo "FAIL: $1/$f differs from one run"; exit 1; }
  done
}
"$tograsp" $q $m --out "$work/two" --shard 1/2
[[ ! -e "$work/two/summary.md" ]] || { echo "FAIL: outputs before every shard was done"; exit 1; }
"$tograsp" $q $m --out "$work/two" --shard 0/2
same "$work/two"
"$tograsp" $q merge "$work/two" > /dev/null
# Shards on machines without a shared folder, merged afterwards.
for i in 0 1; do "$tograsp" $q $m --out "$work/part$i" --shard $i/2; done
"$tograsp" $q merge "$work/part0" "$work/part1" --out "$work/merged" > /dev/null
same "$work/merged"

# Killed once some chunks are written, then resumed.
"$tograsp" $q $m --out "$work/killed" &
pid=$!
for _ in $(seq 400); do
  (($(ls "$work/killed/chunks" 2> /dev/null | grep -c jsonl) >= 3)) && break
  sleep 0.02
done
kill -9 $pid 2> /dev/null || true
wait $pid 2> /dev/null || true
done_chunks=$(ls "$work/killed/chunks" | grep -c jsonl || true)
"$tograsp" $q $m --out "$work/killed" --resume
for f in rejected.jsonl $(cd "$work/one" && ls grasps/*/*.jsonl); do
  python3 - "$work/one/$f" "$work/killed/$f" <<'P'
import json, sys
a = [json.loads(l) for l in open(sys.argv[1])]
b = [json.loads(l) for l in open(sys.argv[2])]
assert len(a) == len(b), (sys.argv[2], len(a), len(b))
for x, y in zip(a, b):
    assert x == y, (x, y)
P
done
echo "ok: records for every image, no_hand for a blank one, refuse, shards = one run" \
  "(shared or merged folders), resume after a kill with $done_chunks chunks written = one run"
