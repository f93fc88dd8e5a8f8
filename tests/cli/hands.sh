#!/usr/bin/env bash
# tograsp hands detect end to end (skipped without the models of scripts/install-deps.sh): an
# image without a hand gets a record saying so and an overlay, exit 0; with the real photos, a
# hand with 21 landmarks and, given a field of view, our fitted hand.
set -euo pipefail
tograsp=$1 data=${2:-}
models=$(cd "$(dirname "$0")/../.." && pwd)/models
[[ -f $models/mediapipe/VERSION ]] || { echo "no $models/mediapipe: skipped"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 -c "import struct, sys, zlib
chunk = lambda t, d: struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d))
rows = b''.join(b'\x00' + b'\xff' * 3 * 64 for _ in range(48))
sys.stdout.buffer.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', 64, 48, 8, 2, 0, 0, 0))
                        + chunk(b'IDAT', zlib.compress(rows)) + chunk(b'IEND', b''))" > "$work/blank.png"
images=("$work/blank.png")
photo=$data/photos-ho3d/train_SS1_0366.png
[[ -n $data && -f $photo ]] && images+=("$photo")
"$tograsp" --log-level warn hands detect --image "${images[@]}" --fov 55 --out "$work/out" > /dev/null
python3 - "$work/out" "${#images[@]}" <<'P'
import json, os, sys
out, n = sys.argv[1], int(sys.argv[2])
blank = json.load(open(os.path.join(out, "blank.json")))
if blank["hands"] != [] or (blank["width"], blank["height"]) != (64, 48):
    sys.exit(f"FAIL: the blank image's record {blank}")
for f in ("blank.png", "overlays.png", "hands.md"):
    if not os.path.getsize(os.path.join(out, f)):
        sys.exit(f"FAIL: {f} missing or empty")
if n == 2:
    hands = json.load(open(os.path.join(out, "train_SS1_0366.json")))["hands"]
    if len(hands) != 1 or len(hands[0]["landmarks_px"]) != 21 or "fit" not in hands[0]:
        sys.exit(f"FAIL: the photo's hands {hands}")
    if len(hands[0]["fit"]["beta_rad"]) != 21 or hands[0]["fit"]["p_hand_m"][2] <= 0:
        sys.exit(f"FAIL: the fit {hands[0]['fit']}")
print(f"hands detect: {n} images, records and overlays as expected")
P
