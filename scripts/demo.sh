#!/usr/bin/env bash
# Fresh machine to demo: install dependencies, build, run `tograsp demo` (report in demo-out/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
T="${TOGRASP_BUILD_DIR:-build}/apps/tograsp/tograsp"
# The release HOPS retrieves from the procedural library it was trained with: not shipped, as
# it is made again, identically, in seconds (models/MODELS.md).
if [[ -d models/hops && ! -d models/library ]]; then
  "$T" --seed 1 objects generate --count 300 --out models/library
fi
"$T" demo --out "${TOGRASP_DEMO_OUT:-demo-out}" "$@"
