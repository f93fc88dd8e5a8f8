#!/usr/bin/env bash
#SBATCH --job-name=tograsp-merge
#SBATCH --output=tograsp-merge-%j.out
# Checks and merges the shards of a stage: sbatch merge.sbatch FOLDER... [--out NEW]
# (`tograsp merge`; one folder the shards shared is checked in place).
set -euo pipefail
exec "${TOGRASP:-tograsp}" merge "$@"
