#!/usr/bin/env bash
# Runs one bad-input case of cases.txt against the built tograsp and checks the contract:
# non-zero exit without a crash, exactly one line on stderr matching the case's pattern,
# no output path created and no temporary file left behind.
set -euo pipefail
tograsp=$1 cases=$2 name=$3

line=$(grep -E "^${name} \|" "$cases") || { echo "no case '$name'"; exit 1; }
args=$(echo "$line" | awk -F' [|] ' '{print $2}')
pattern=$(echo "$line" | awk -F' [|] ' '{print $3}')

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
IN=$work/in OUT=$work/out
mkdir -p "$IN" "$IN/emptylib" "$IN/badlib/knife/knife_0000"

# Fixtures.
: > "$IN/empty.obj"
printf 'ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\n' > "$IN/truncated.ply"
printf 'ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nend_header\n\001\002' > "$IN/truncated_body.ply"
head -c 300 /dev/urandom > "$IN/garbage.stl"
printf 'v 0 0 0\nv nan 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\n' > "$IN/nan.obj"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\n' > "$IN/degenerate.obj"
# A 200 x 20 x 10 box written in millimetres.
printf 'v 0 0 0\nv 200 0 0\nv 200 20 0\nv 0 20 0\nv 0 0 10\nv 200 0 10\nv 200 20 10\nv 0 20 10\n' > "$IN/box.obj"
printf 'f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n' >> "$IN/box.obj"
printf 'OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n' > "$IN/tet.off"
printf '#binvox 1\ndim 4 4 4\ndata\n\001' > "$IN/x.binvox"
printf 'categories:\n  knife: [unclosed\n' > "$IN/bad.yaml"
: > "$IN/empty.yaml"
printf 'categories:\n  knife:\n    frame: f\n    symmetry: {type: reflection, axis: z}\n    length: [0.2, 0.3]\n    parts: [handle]\n    taks: [cut]\n' > "$IN/typo.yaml"
printf 'categories:\n  knife:\n    frame: f\n    symmetry: {type: reflection, axis: z}\n    length: long\n    parts: [handle]\n    tasks: [cut]\n' > "$IN/wrongtype.yaml"
printf 'objects:\n  per_categroy: 3\n' > "$IN/demotypo.yaml"
printf '{"split": "train", ' > "$IN/badlib/knife/knife_0000/meta.json"
mkdir -p "$IN/badgrasps/knife"
printf '{"rule": "realistic", "T_object_hand": [[1,0]]}\n' > "$IN/badgrasps/knife/knife_0000.jsonl"
if [[ "$args" == *IN/implib* ]]; then
  "$tograsp" --log-level off objects import --category knife --in "$IN/box.obj" --scale 0.001 --up +x --out "$IN/implib"
fi
mkdir -p "$IN/emptyfhb/Hand_pose_annotation_v1" "$IN/badfhb/Hand_pose_annotation_v1/S1/pour/1"
printf '0 1 2 3\n' > "$IN/badfhb/Hand_pose_annotation_v1/S1/pour/1/skeleton.txt"
mkdir -p "$IN/models/library" "$IN/act"
printf '\x89PNG\r\n' > "$IN/act/a.png"
printf 'a.png 3 pour\n' > "$IN/act/labels.txt"
printf 'a.png pour\n' > "$IN/act/twofields.txt"
printf 'a.png 3 juggle\n' > "$IN/act/badtask.txt"
printf 'nope.png 3 pour\n' > "$IN/act/noimage.txt"
printf '# nothing\n' > "$IN/act/empty.txt"
mkdir -p "$IN/orphan/knife"
printf '{}\n' > "$IN/orphan/knife/knife_0099.jsonl"
if [[ "$args" == *IN/lib1* ]]; then
  "$tograsp" --log-level off objects generate --category knife --count 1 --out "$IN/lib1"
fi
if [[ "$args" == *IN/lib1/grasps* ]]; then
  "$tograsp" --log-level off grasps plan --lib "$IN/lib1" --per-object 1
fi
# Shards of a grasps plan run: both parts, a part of another run, a copy with a cut output, and
# a corrupt record.
if [[ "$args" == *IN/pg* ]]; then
  "$tograsp" --log-level off objects generate --category knife --count 2 --out "$IN/pglib"
  for i in 0 1; do
    "$tograsp" --log-level off grasps plan --lib "$IN/pglib" --per-object 1 --shard $i/2 --out "$IN/pg$i"
    cp -r "$IN/pg$i" "$IN/pgt$i"
  done
  "$tograsp" --log-level off grasps plan --lib "$IN/pglib" --per-object 2 --shard 1/2 --out "$IN/pgx1"
  f=$(find "$IN"/pgt? -name '*_000?.jsonl' | head -1)
  truncate -s 10 "$f"
fi
mkdir -p "$IN/badpart/parts"
printf '{"format": 1, "stage": ' > "$IN/badpart/parts/mine-0of1.json"
# Robot-side inputs: an organised 32 x 24 cloud of a plane (no tag in its grey image), an
# all-NaN cloud, bad intrinsics and robot files, and a simulated view.
{
  printf 'VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 32\nHEIGHT 24\n'
  printf 'VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 768\nDATA ascii\n'
  for r in $(seq 0 23); do for c in $(seq 0 31); do
    echo "$(( c - 16 ))e-2 $(( r - 12 ))e-2 0.8"
  done; done
} > "$IN/plane.pcd"
printf 'VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\nnan nan nan\nnan nan nan\nnan nan nan\nnan nan nan\n' > "$IN/nan.pcd"
sed 's/^VIEWPOINT .*/VIEWPOINT 0 0 0 0 0 0 0/' "$IN/plane.pcd" > "$IN/badviewpoint.pcd"
# A floor 20 cm below the camera and a wall 1 m in front of it, nothing standing, and the floor
# alone: unorganised.
{
  printf 'VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1200\nHEIGHT 1\n'
  printf 'POINTS 1200\nDATA ascii\n'
  for a in $(seq 0 29); do for b in $(seq 0 19); do
    echo "$(( a * 2 - 30 ))e-2 0.2 $(( b * 2 + 60 ))e-2"
    echo "$(( a * 2 - 30 ))e-2 $(( b * 2 - 20 ))e-2 1.0"
  done; done
} > "$IN/wallfloor.pcd"
{
  printf 'VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 600\nHEIGHT 1\n'
  printf 'POINTS 600\nDATA ascii\n'
  grep ' 0.2 ' "$IN/wallfloor.pcd"
} > "$IN/oneplane.pcd"
head -c 500 /dev/urandom > "$IN/garbage.pcd"
# Headers that declare more than their files hold (or than the caps).
pcdh='VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n'
printf "${pcdh}WIDTH 1000000000\nHEIGHT 1\nPOINTS 1000000000\nDATA ascii\n0 0 0.5\n" > "$IN/billion.pcd"
printf "${pcdh}WIDTH 1000000\nHEIGHT 1\nPOINTS 1000000\nDATA binary\n0123456789abcdef" > "$IN/short.pcd"
printf "${pcdh}WIDTH 1000\nHEIGHT 1\nPOINTS 1000\nDATA binary_compressed\n\100\000\000\000\340\056\000\000abcdefghijklmnop" > "$IN/short_lzf.pcd"
printf "${pcdh}WIDTH 3\nHEIGHT 2\nPOINTS 5\nDATA ascii\n0 0 1\n" > "$IN/mismatch.pcd"
printf 'ply\nformat ascii 1.0\nelement vertex 4000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 1\n' > "$IN/lie.ply"
printf 'v 1e30 0 0\nv 0 1e30 0\nv 0 0 1e30\nf 1 2 3\n' > "$IN/huge.obj"
# A PNG declaring 60000 x 60000 pixels (its chunks' CRCs right) with an empty IDAT.
python3 -c "import struct, sys, zlib
chunk = lambda t, d: struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d))
ihdr = struct.pack('>IIBBBBB', 60000, 60000, 8, 2, 0, 0, 0)
sys.stdout.buffer.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', ihdr) + chunk(b'IDAT', b'') + chunk(b'IEND', b''))" > "$IN/huge.png"
# An 8 x 8 white PNG, and two models folders for `hands detect`: a non-TFLite palm model, and
# a TFLite one with an operator the loader does not run (tests/data/unsupported_op.tflite).
python3 -c "import struct, sys, zlib
chunk = lambda t, d: struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d))
ihdr = struct.pack('>IIBBBBB', 8, 8, 8, 2, 0, 0, 0)
rows = b''.join(b'\\x00' + b'\\xff' * 24 for _ in range(8))
sys.stdout.buffer.write(b'\\x89PNG\\r\\n\\x1a\\n' + chunk(b'IHDR', ihdr) + chunk(b'IDAT', zlib.compress(rows)) + chunk(b'IEND', b''))" > "$IN/white.png"
mkdir -p "$IN/same" "$IN/mpbad/mediapipe" "$IN/mpop/mediapipe"
cp "$IN/white.png" "$IN/same/white.png"
echo "not a model" > "$IN/mpbad/mediapipe/palm_detection_full.tflite"
cp "$(dirname "$0")/../data/unsupported_op.tflite" "$IN/mpop/mediapipe/palm_detection_full.tflite"
printf 'fx: -1\nfy: 500\ncx: 320\ncy: 240\nwidth: 640\nheight: 480\n' > "$IN/badk.yaml"
printf 'fx: 250\nfy: 250\ncx: 160\ncy: 120\nwidth: 320\nheight: 240\n' > "$IN/smallk.yaml"
printf 'objects:\n  mug: {file: box.obj, category: cup, rest: body, parts: {}}\n' > "$IN/badparts.yaml"
printf 'T_base_camera: [1, 0, 0, 0,  0, 2, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]\n' > "$IN/badrobot.yaml"
# The wide gripper's config, and a models folder whose TOG-S for it is the Franka Hand's.
repo=$(cd "$(dirname "$0")/../.." && pwd)
cp "$repo/configs/gripper-robotiq-2f-140.yaml" "$IN/wide.yaml"
sed 's/^max_opening: 0.14/max_opening: -0.14/' "$IN/wide.yaml" > "$IN/badwide.yaml"
sed 's/^max_opening: 0.14/max_opening: 0/' "$IN/wide.yaml" > "$IN/shut.yaml"
sed 's/^translation_sd: .*/translation_sd: -0.002/' "$repo/configs/execution.yaml" > "$IN/negerr.yaml"
sed 's/^friction: .*/friction: [1.0, 0.5]/' "$repo/configs/execution.yaml" > "$IN/badfriction.yaml"
mkdir -p "$IN/gm"
ln -s "$repo/models/togt" "$IN/gm/togt"
ln -s "$repo/models/togs" "$IN/gm/togs-robotiq-2f-140"
# A TOG-S whose recorded positive weight is below 1.
mkdir -p "$IN/bw/togs"
ln -s "$repo/models/togt" "$IN/bw/togt"
ln -s "$repo/models/togs/tog.pt" "$IN/bw/togs/tog.pt"
sed 's/"positive_weight": [0-9.]*/"positive_weight": 0.5/' "$repo/models/togs/tog.pt.json" > "$IN/bw/togs/tog.pt.json"
if [[ "$args" == *IN/view/* ]]; then
  "$tograsp" --log-level off objects generate --category knife --count 1 --out "$IN/viewlib"
  "$tograsp" --log-level off view simulate --lib "$IN/viewlib" --id knife_0000 --out "$IN/view"
fi
find "$work" -type f -print0 | xargs -0 md5sum | sort > "$work.before"

args=${args//IN/$IN}
args=${args//OUT/$OUT}
pattern=${pattern//OUT/$OUT}
[[ "$args" == *--log-level* ]] || args="--log-level warn $args"

set +e
# shellcheck disable=SC2086
"$tograsp" $args > "$work/stdout" 2> "$work/stderr"
rc=$?
set -e

fail() { echo "FAIL [$name]: $*"; echo "--- stderr:"; cat "$work/stderr"; exit 1; }
(( rc != 0 )) || fail "exit code 0"
(( rc < 128 )) || fail "killed by a signal (exit $rc)"
lines=$(wc -l < "$work/stderr")
[[ $lines -eq 1 ]] || fail "expected one line on stderr, got $lines"
grep -qE "^tograsp: error: " "$work/stderr" || fail "message does not start with 'tograsp: error: '"
grep -qE -- "$pattern" "$work/stderr" || fail "message does not match /$pattern/"
[[ ! -e "$OUT" ]] || fail "output $OUT was created"
tmp=$(find "$work" -name '.*.tmp-*' | head -1)
[[ -z "$tmp" ]] || fail "temporary file left: $tmp"
find "$work" -type f ! -name stdout ! -name stderr -print0 | xargs -0 md5sum | sort > "$work.after"
if ! diff -q "$work.before" "$work.after" > /dev/null; then
  rm -f "$work.before" "$work.after"
  fail "input files changed"
fi
rm -f "$work.before" "$work.after"
echo "ok [$name] exit $rc: $(cat "$work/stderr")"
