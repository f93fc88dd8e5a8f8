#!/usr/bin/env bash
# HOPS end to end on a tiny dataset: train, refuse to overwrite, resume (equal to one longer
# run), evaluate, predict.
set -euo pipefail
tograsp=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
q="--log-level warn --seed 3 --threads 2"
"$tograsp" $q objects generate --count 2 --out "$work/lib"
"$tograsp" $q grasps plan --lib "$work/lib" --per-object 1
"$tograsp" $q synth generate --lib "$work/lib" --grasps "$work/lib/grasps/realistic" \
  --count 48 --image-size 32 --crop-size 16 --out "$work/data"
t="hops train --data $work/data --batch 8"
# The resumed run must equal one longer run; a cosine rate depends on --epochs, so constant here.
"$tograsp" $q $t --epochs 3 --out "$work/cos"
python3 - "$work/cos/metrics.jsonl" <<'P'
import json, math, sys
rates = [json.loads(l)["lr"] for l in open(sys.argv[1])]
want = [1e-3 * 0.5 * (1 + math.cos(math.pi * e / 3)) for e in range(3)]
if any(abs(r - w) > 1e-9 for r, w in zip(rates, want)) or len(rates) != 3:
    sys.exit(f"FAIL: learning rates {rates}, expected the cosine {want}")
P
t="$t --constant-lr"
"$tograsp" $q $t --epochs 3 --out "$work/m3"
"$tograsp" $q $t --epochs 2 --out "$work/m2"
if "$tograsp" $q $t --epochs 3 --out "$work/m2" 2> /dev/null; then
  echo "FAIL: an existing model was overwritten without --resume"; exit 1
fi
"$tograsp" $q $t --epochs 3 --out "$work/m2" --resume
[[ $(wc -l < "$work/m2/metrics.jsonl") == 3 ]] || { echo "FAIL: resume did not add one epoch"; exit 1; }
# A model of another shape (no crop boxes, no hand input) started from m3's weights.
"$tograsp" ${q/warn/info} $t --epochs 1 --init "$work/m3" --no-crop-boxes --no-hand-input \
  --out "$work/init" > "$work/init.log" 2>&1
grep -q "tensors copied, 0 left as seeded" "$work/init.log" || { echo "FAIL: --init"; exit 1; }
# Weight averaging: two models of one run averaged and their batch norm settled, no training;
# --epochs 0 without --init, and models of two networks, are refused.
"$tograsp" ${q/warn/info} $t --epochs 0 --init "$work/m3" --init "$work/cos" --out "$work/avg" \
  > "$work/avg.log" 2>&1
grep -q "(the mean of 2 models)" "$work/avg.log" || { echo "FAIL: --init twice"; exit 1; }
[[ -f "$work/avg/last.pt" && ! -s "$work/avg/metrics.jsonl" ]] || { echo "FAIL: averaged model"; exit 1; }
# Resumed, the averaged model trains from epoch 0 on its own weights: --init is for new runs only.
"$tograsp" ${q/warn/info} $t --epochs 1 --resume --init "$work/m3" --out "$work/avg" \
  > "$work/avg2.log" 2>&1
! grep -q "tensors copied" "$work/avg2.log" && [[ $(wc -l < "$work/avg/metrics.jsonl") == 1 ]] ||
  { echo "FAIL: a resumed averaged model"; exit 1; }
if "$tograsp" $q $t --epochs 0 --out "$work/noinit" 2> "$work/err"; then
  echo "FAIL: --epochs 0 without --init trained nothing and succeeded"; exit 1
fi
grep -q "0 only with --init" "$work/err" && [[ ! -e "$work/noinit" ]] || { echo "FAIL: --epochs 0"; exit 1; }
if "$tograsp" $q $t --epochs 0 --init "$work/m3" --init "$work/init" --out "$work/mixed" \
  2> "$work/err"; then
  echo "FAIL: models of two networks averaged"; exit 1
fi
grep -q "init/last.pt.json" "$work/err" && [[ ! -e "$work/mixed/last.pt" ]] || {
  echo "FAIL: mixed --init"; exit 1; }
python3 - "$work" <<'P'
import json, sys
a = [json.loads(l) for l in open(sys.argv[1] + "/m3/metrics.jsonl")]
b = [json.loads(l) for l in open(sys.argv[1] + "/m2/metrics.jsonl")]
for x, y in zip(a, b):
    for k in ("train_loss", "val_loss"):
        if x[k] is None or y[k] is None:  # null: no validation data (this set has no val split)
            if x[k] != y[k]:
                sys.exit(f"FAIL: resumed epoch {x['epoch']} {k} {y[k]} != {x[k]}")
        elif abs(x[k] - y[k]) > 1e-4 * max(1.0, abs(x[k])):
            sys.exit(f"FAIL: resumed epoch {x['epoch']} {k} {y[k]} != {x[k]}")
P
"$tograsp" $q hops eval --model a="$work/m3" --model b="$work/m2" --data "$work/data" \
  --out "$work/eval" > /dev/null
grep -q "Shape retrieval F1" "$work/eval/eval.md" || { echo "FAIL: no F1 table"; exit 1; }
# One line per sample, whose means are the table's.
python3 - "$work/eval" <<'P'
import json, sys
d = sys.argv[1]
table = json.load(open(d + "/eval.json"))["a"]["all"]
rows = [json.loads(l) for l in open(d + "/samples-a.jsonl")]
assert len(rows) == table["samples"], (len(rows), table["samples"])
for k in ("object_position_mm", "object_orientation_deg", "shape_f1"):
    mean = sum(r[k] for r in rows) / len(rows)
    assert abs(mean - table[k]) < 1e-6 * max(1, abs(mean)), (k, mean, table[k])
assert all(0 <= r["main_axis_deg"] <= 180 and r["object_crop_px"] > 0 for r in rows)
assert all(len(r["W_O"]) == 3 and len(r["W_O_true"][2]) == 3 for r in rows)
P
index=$(python3 -c "
import json, glob, sys
for f in sorted(glob.glob('$work/data/shards/*/samples.jsonl')):
    for l in open(f):
        j = json.loads(l)
        if j['split'] == 'test': print(j['index']); sys.exit()")
"$tograsp" $q hops predict --model "$work/m3" --data "$work/data" --index "$index" --out "$work/p"
python3 - "$work/p/prediction.json" <<'P'
import json, sys
p = json.load(open(sys.argv[1]))["predictions"][0]
o = p["object"]
assert o["mesh_id"].startswith(o["category"] + "_"), o
assert 0 < o["probability"] < 1, o
assert len(p["hand"]["beta"]) == 21 and len(p["hand"]["keypoints"]) == 21
P
[[ -s "$work/p/overlay.png" ]] || { echo "FAIL: no overlay"; exit 1; }
# The same sample as a user's image: the hand box from its labels, the label mask as the mask.
read -r image mask box < <(python3 -c "
import json, glob
for f in sorted(glob.glob('$work/data/shards/*/samples.jsonl')):
    for l in open(f):
        j = json.loads(l)
        if j['index'] == $index:
            d = f.rsplit('/', 1)[0]
            print(d + '/' + j['files']['x'], d + '/' + j['files']['mask'], ','.join(map(str, j['box_hand'])))")
"$tograsp" $q hops predict --model "$work/m3" --lib "$work/lib" --image "$image" \
  --object-mask "$mask" --hand-box "$box" --category knife --fov 60 --out "$work/p2"
python3 - "$work/p2/prediction.json" <<'P'
import json, sys
p = json.load(open(sys.argv[1]))["predictions"][0]
assert p["camera"]["width"] == 32 and p["object"]["mesh_id"].startswith("knife_"), p["camera"]
P

# Data-parallel (docs/scale.md): two processes, each with half of every batch, train as one
# process that takes each batch in two shares; rank 1 writes nothing.
same_losses() {
  python3 - "$1" "$2" <<'P'
import json, sys
a, b = ([json.loads(l)["train_loss"] for l in open(f)] for f in sys.argv[1:])
assert len(a) == len(b) == 2, (a, b)
for x, y in zip(a, b):
    assert abs(x - y) <= 1e-4 * max(1.0, abs(x)), f"FAIL: {sys.argv[2]}: train loss {y} != {x}"
P
}
port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
for net in hops seg; do
  t="$net train --data $work/data --batch 8 --epochs 2"
  [[ $net == seg ]] && t="$t --size 32 --width 8"
  # One thread like each rank: LibTorch's sums differ with the thread count, and a few steps
  # of Adam can grow that rounding past the tolerance.
  "$tograsp" ${q/--threads 2/--threads 1} $t --accumulate 2 --out "$work/$net-acc"
  d="--dist-world 2 --dist-store 127.0.0.1:$(port)"
  "$tograsp" ${q/--threads 2/--threads 1} $t $d --dist-rank 1 --out "$work/$net-rank1" &
  pid=$!
  "$tograsp" ${q/--threads 2/--threads 1} $t $d --dist-rank 0 --out "$work/$net-two"
  wait $pid
  [[ ! -e "$work/$net-rank1" ]] || { echo "FAIL: $net: rank 1 wrote its --out"; exit 1; }
  same_losses "$work/$net-acc/metrics.jsonl" "$work/$net-two/metrics.jsonl"
done
echo "ok: train, refuse, resume = one run, eval of two models, predict a sample and an image;" \
  "2 ranks of hops / seg train = 1 process with --accumulate 2"
