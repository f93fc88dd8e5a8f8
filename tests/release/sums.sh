#!/usr/bin/env bash
# The release models' files match the sha256 sums that models/SHA256SUMS lists, and MODELS.md
# quotes every one of them and the sum of SHA256SUMS itself (a model retrained without its card
# fails here). Exit 77 (skip) when models/ ships none.
set -euo pipefail
models=$1
[[ -f $models/SHA256SUMS ]] || { echo "no $models/SHA256SUMS: no release models"; exit 77; }
cd "$models"
sha256sum --check --strict --quiet SHA256SUMS
while read -r sum file; do
  grep -q "$sum" MODELS.md || { echo "MODELS.md does not give the sha256 of $file ($sum)"; exit 1; }
done < SHA256SUMS
own=$(sha256sum SHA256SUMS | cut -d' ' -f1)
grep -q "$own" MODELS.md || { echo "MODELS.md does not give the sha256 of SHA256SUMS ($own)"; exit 1; }
echo "$(wc -l < SHA256SUMS) release model files match SHA256SUMS and MODELS.md"
