#!/usr/bin/env bash
#SBATCH --job-name=tograsp-train
#SBATCH --output=tograsp-train-%j.out
# Data-parallel training on Slurm tasks (docs/scale.md), one rank per task:
#   sbatch --nodes=4 --ntasks-per-node=1 --cpus-per-task=16 train.sbatch togs train --lib lib --out togs
# Every task gets WORLD_SIZE (SLURM_NTASKS), RANK (SLURM_PROCID), MASTER_ADDR (the first node)
# and MASTER_PORT (29500 unless set); rank 0 serves the TCPStore and writes the outputs.
set -euo pipefail
MASTER_ADDR=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n 1)
export MASTER_ADDR MASTER_PORT=${MASTER_PORT:-29500} WORLD_SIZE=$SLURM_NTASKS
threads=()
[[ -n ${SLURM_CPUS_PER_TASK:-} && " $* " != *" --threads "* ]] &&
  threads=(--threads "$SLURM_CPUS_PER_TASK")
exec srun bash -c 'RANK=$SLURM_PROCID exec "$0" "$@"' "${TOGRASP:-tograsp}" "${threads[@]}" "$@"
