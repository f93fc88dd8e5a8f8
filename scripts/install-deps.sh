#!/usr/bin/env bash
# Installs every Debian package tograsp needs (idempotent: only what is missing).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config clang-format
  clang libclang-rt-14-dev # sanitizer and libFuzzer builds (scripts/sanitize.sh, scripts/fuzz.sh)
  libeigen3-dev            # poses, linear algebra
  libyaml-cpp-dev          # configs
  nlohmann-json3-dev       # metadata, settings
  libspdlog-dev libfmt-dev # logging
  libcli11-dev             # the CLI
  libassimp-dev            # mesh import / export
  libopencv-dev            # images, pictures, ONNX models (OpenCV DNN)
  libpng-dev libjpeg-dev   # image headers checked before OpenCV decodes (core::read_image)
  libonnx-dev              # ONNX protobuf classes: the tests write a small ONNX model
  libembree-dev            # ray casting (rendering)
  libceres-dev             # hand inverse kinematics
  libtinyxml2-dev          # GraspIt! hand files
  libqhull-dev             # wrench-space hulls (grasp quality); MuJoCo's CMake config needs it too
  libmujoco-dev libgl-dev  # physics: stability labels (its CMake config wants OpenGL headers)
  libpcl-dev               # robot side: point clouds (PCD / PLY, RANSAC, clusters, normals)
  libapriltag-dev          # robot side: fiducial tags
  liborocos-kdl-dev libkdl-parser-dev liburdfdom-dev  # robot side: URDF inverse kinematics
  libtorch-dev             # networks (CPU)
  libflatbuffers-dev       # reading TFLite model files (the MediaPipe Hands models)
  libopenblas0-openmp      # without it LibTorch uses the reference BLAS, 20-40x slower
  libgloo-dev              # headers of the c10d Gloo process group (data-parallel training)
  slurmctld slurmd slurm-client munge  # the Slurm job arrays' test (a cluster on localhost)
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 time bc          # test and bench scripts: JSON checks, whole-process wall and peak memory
  python3-dev pybind11-dev python3-numpy python3-pytest python3-sklearn  # the Python module (python/), its tests, analysis/contact_probe.py
  python3-open3d xvfb xauth  # examples/python: Open3D, whose window needs an X server (Xvfb)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SUDO=""
[[ $(id -u) -eq 0 ]] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# MediaPipe Hands' pretrained models (Apache-2.0), from the npm registry, pinned and checked:
# the landmark models are files of the package, the palm detectors byte ranges of its packed
# assets (as hands_solution_packed_assets_loader.js lists them). Into models/mediapipe/.
install_mediapipe() {
  local version=0.4.1675469240
  local sum=bdd5be939c60cbd72a49f4b6141407683cf2a67263598e1a44757d70b3dfcb8a
  local here dest
  here="$(cd "$(dirname "$0")" && pwd)"
  dest="$(cd "$here/.." && pwd)/models/mediapipe"
  if [[ -f $dest/VERSION && $(cat "$dest/VERSION") == "$version" ]]; then
    echo "install-deps: MediaPipe Hands $version present"
    return
  fi
  if ! command -v npm >/dev/null; then
    $SUDO apt-get install -y -qq --no-install-recommends npm
  fi
  local tmp
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' RETURN
  (cd "$tmp" && npm pack --silent "@mediapipe/hands@$version" >/dev/null)
  local tgz="$tmp/mediapipe-hands-$version.tgz"
  echo "$sum  $tgz" | sha256sum --check --quiet
  tar -xzf "$tgz" -C "$tmp"
  local p="$tmp/package" part="$tmp/models"
  mkdir -p "$part"
  cp "$p/hand_landmark_full.tflite" "$p/hand_landmark_lite.tflite" "$p/README.md" "$part/"
  # dd with byte counts: skip=11 count=2341280 is [11, 2341291), then [2341291, 4326731).
  dd if="$p/hands_solution_packed_assets.data" of="$part/palm_detection_full.tflite" \
     iflag=skip_bytes,count_bytes skip=11 count=2341280 status=none
  dd if="$p/hands_solution_packed_assets.data" of="$part/palm_detection_lite.tflite" \
     iflag=skip_bytes,count_bytes skip=2341291 count=1985440 status=none
  (cd "$part" && sha256sum --check --quiet <<SUMS
$(cat "$here/mediapipe.sha256")
SUMS
  )
  echo "$version" >"$part/VERSION"
  chmod 644 "$part"/*
  rm -rf "$dest"
  mkdir -p "$(dirname "$dest")"
  mv "$part" "$dest"
  echo "install-deps: MediaPipe Hands $version into $dest"
}
install_mediapipe
