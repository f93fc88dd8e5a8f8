#!/usr/bin/env bash
# Configures and builds tograsp (Release) into ${TOGRASP_BUILD_DIR:-build}.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${TOGRASP_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build" --parallel "$(nproc)"
