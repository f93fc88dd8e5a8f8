#!/usr/bin/env bash
# Copies trained models from a scripts/train-models.sh folder into models/ (weights, their
# descriptions, metrics and loss curves; no optimizer state) and rewrites models/SHA256SUMS.
# MODELS.md must then be updated by hand with the evaluation and the new sums (the test
# release_model_sums checks that it quotes every one).
#   scripts/install-models.sh train-run togs togt …   (default: every model in train-run/models)
set -euo pipefail
cd "$(dirname "$0")/.."
run=${1:?usage: scripts/install-models.sh RUN [NAME…]}
shift
names=("$@")
[[ ${#names[@]} -gt 0 ]] || mapfile -t names < <(ls "$run/models")
for n in "${names[@]}"; do
  src=$run/models/$n
  [[ -d $src && ! -L $src ]] || { echo "install-models: $src is not a model folder" >&2; exit 2; }
  rm -rf "models/$n.new"
  mkdir -p "models/$n.new"
  for f in "$src"/*.pt "$src"/*.pt.json "$src"/metrics.jsonl "$src"/training.png "$src"/settings.json; do
    if [[ -e $f && $f != *optimizer* ]]; then cp "$f" "models/$n.new/"; fi
  done
  rm -rf "models/$n" && mv "models/$n.new" "models/$n"
done
# library/ is generated on the user's machine (scripts/demo.sh) and mediapipe/ installed by
# scripts/install-deps.sh: neither is shipped.
(cd models && find . \( -path ./library -o -path ./mediapipe \) -prune -o -type f ! -name SHA256SUMS ! -name MODELS.md -print | sed 's|^\./||' | sort | xargs sha256sum > SHA256SUMS)
du -sh models
cat models/SHA256SUMS
echo "SHA256SUMS: $(sha256sum models/SHA256SUMS | cut -d' ' -f1) (put it and the sums above in MODELS.md)"
