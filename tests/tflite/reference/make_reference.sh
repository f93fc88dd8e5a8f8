#!/usr/bin/env bash
# Writes tests/data/mediapipe_reference.json: the MediaPipe landmark models' outputs from Arm NN
# (Debian 12's 20.08, CpuRef backend), an implementation independent of ours, on the
# deterministic pattern of test_tflite.cpp and on one real photo, for the test
# TfliteModel.LandmarksMatchArmNN. Needs the models (scripts/install-deps.sh), the packages
# libarmnntfliteparser-dev and libarmnn-cpuref-backend22 (not project dependencies) and
# ../shared/data. Arm NN refuses the models as shipped, so their fp16 weights are folded first.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../../.." && pwd)
photo=${TOGRASP_DATA:-$repo/../shared/data}/photos-ho3d/train_SS1_0366.png
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
g++ -O2 -std=c++17 "$here/armnn_reference.cpp" -o "$tmp/armnn_reference" \
  $(pkg-config --cflags --libs opencv4) -larmnn -larmnnTfLiteParser
{
  echo '{"about": "Outputs of the MediaPipe landmark models (fp16 weights folded to fp32) from Arm NN 20.08 CpuRef, by tests/tflite/reference/make_reference.sh; inputs: the pattern of test_tflite.cpp and photos-ho3d/train_SS1_0366.png as RGB / 255",'
  first=1
  for model in hand_landmark_full hand_landmark_lite; do
    python3 "$here/fold_fp16.py" "$repo/models/mediapipe/$model.tflite" "$tmp/$model.tflite" >&2
    for input in pattern photo; do
      arg=$([[ $input == pattern ]] && echo pattern || echo "$photo")
      ((first)) || echo ","
      first=0
      printf '"%s/%s": ' "$model" "$input"
      "$tmp/armnn_reference" "$tmp/$model.tflite" "$arg"
    done
  done
  echo "}"
} > "$repo/tests/data/mediapipe_reference.json"
python3 -c "import json, sys; d = json.load(open(sys.argv[1])); print(len(d) - 1, 'reference runs')" \
  "$repo/tests/data/mediapipe_reference.json"
