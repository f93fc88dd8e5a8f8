#!/usr/bin/env bash
# Outputs into a full or a read-only folder (small tmpfs mounts; skipped where mounting is not
# allowed): every writing command ends with exit 3 and one line naming the file it could not
# write, leaves no temporary file, and the outputs of earlier runs in that folder are intact.
set -euo pipefail
tograsp=$1
work=$(mktemp -d)
full=$work/full ro=$work/ro
mkdir -p "$full" "$ro"
cleanup() {
  umount "$full" 2>/dev/null || true
  umount "$ro" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
if ! mount -t tmpfs -o size=2m tmpfs "$full" 2>/dev/null; then
  echo "skip: cannot mount a tmpfs here (needs root)"
  exit 77
fi
mount -t tmpfs -o size=64m tmpfs "$ro"
q="--log-level error --seed 3"
fail() {
  echo "FAIL [$1]: $2"
  cat "$work/err"
  exit 1
}
sums() { (cd "$1" && find . -type f ! -name filler -print0 | sort -z | xargs -0 md5sum); }
# refused NAME DIR CMD…: CMD writing into DIR exits 3 with one line, DIR's files as before.
refused() {
  local name=$1 dir=$2
  shift 2
  local before rc=0
  before=$(sums "$dir")
  "$tograsp" $q "$@" > /dev/null 2> "$work/err" || rc=$?
  [[ $rc -eq 3 ]] || fail "$name" "exit $rc, expected 3"
  [[ $(wc -l < "$work/err") -eq 1 ]] || fail "$name" "expected one line on stderr"
  grep -qE "^tograsp: error: $dir/.*(cannot write|cannot create|Read-only|No space)" "$work/err" ||
    fail "$name" "the message does not name a file of $dir it could not write"
  [[ -z $(find "$dir" -name '.*tmp*' -o -name '*.tmp-*') ]] || fail "$name" "temporary files left"
  [[ $(sums "$dir") == "$before" ]] || fail "$name" "earlier outputs changed"
  echo "ok [$name]: $(cat "$work/err")"
}

# Inputs, on the normal disk.
"$tograsp" $q objects generate --count 2 --out "$work/lib"
"$tograsp" $q grasps plan --lib "$work/lib" --per-object 1 --steps 400 --max-attempts 40
"$tograsp" $q stability label --lib "$work/lib" --per-object 4
for t in cut handover; do
  "$tograsp" $q grasps plan --lib "$work/lib" --task $t --per-object 1 --steps 400 --max-attempts 40
done
"$tograsp" $q synth generate --lib "$work/lib" --grasps "$work/lib/grasps/realistic" --count 16 \
  --image-size 32 --crop-size 16 --out "$work/data"
"$tograsp" $q view simulate --lib "$work/lib" --id knife_0000 --out "$work/view"
printf 'v 0 0 0\nv 0.2 0 0\nv 0 0.02 0\nv 0 0 0.01\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n' > "$work/k.obj"

# Earlier outputs in both folders, then the first filled up and the second made read-only.
for d in "$full" "$ro"; do
  "$tograsp" $q objects generate --count 1 --category knife --out "$d/lib"
  "$tograsp" $q view simulate --lib "$work/lib" --id knife_0000 --out "$d/view"
done
dd if=/dev/zero of="$full/filler" bs=4k 2> /dev/null || true
mount -o remount,ro "$ro"

for d in "$full" "$ro"; do
  n=$(basename "$d")
  refused "$n: objects generate" "$d" objects generate --count 3 --out "$d/lib" --resume
  refused "$n: grasps plan" "$d" grasps plan --lib "$work/lib" --per-object 1 --out "$d/grasps"
  refused "$n: synth generate" "$d" synth generate --lib "$work/lib" \
    --grasps "$work/lib/grasps/realistic" --count 16 --image-size 32 --crop-size 16 --out "$d/data"
  refused "$n: view simulate" "$d" view simulate --lib "$work/lib" --id knife_0000 --out "$d/view2"
  refused "$n: togs train" "$d" togs train --lib "$work/lib" --epochs 1 --out "$d/togs"
  refused "$n: hops train" "$d" hops train --data "$work/data" --epochs 1 --batch 8 --out "$d/hops"
  refused "$n: regions" "$d" regions --lib "$work/lib" --id knife_0000 --task cut --out "$d/regions"
  refused "$n: grasp" "$d" grasp --depth "$work/view/depth.png" --rgb "$work/view/rgb.png" \
    --intrinsics "$work/view/intrinsics.yaml" --task cut --cluster --out "$d/grasp"
  refused "$n: stability label" "$d" stability label --lib "$d/lib" --per-object 2
  refused "$n: togt train" "$d" togt train --lib "$work/lib" --epochs 1 --out "$d/togt"
  refused "$n: seg train" "$d" seg train --data "$work/data" --epochs 1 --batch 8 --size 32 \
    --width 8 --out "$d/seg"
  refused "$n: objects import" "$d" objects import --category knife --in "$work/k.obj" --out "$d/lib"
done
echo "ok: every writer refused a full and a read-only folder in one line, earlier outputs intact"
