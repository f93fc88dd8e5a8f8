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
  libopenblas0-openmp      # without it LibTorch uses the reference BLAS, 20-40x slower
  libgloo-dev              # headers of the c10d Gloo process group (data-parallel training)
  slurmctld slurmd slurm-client munge  # the Slurm job arrays' test (a cluster on localhost)
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 time bc          # test and bench scripts: JSON checks, whole-process wall and peak memory
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[[ $(id -u) -eq 0 ]] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
