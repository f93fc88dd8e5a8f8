#!/usr/bin/env bash
#SBATCH --job-name=tograsp-shard
#SBATCH --output=tograsp-%A_%a.out
# One shard of a sharded tograsp stage (grasps plan, synth generate, stability label, mine):
#   sbatch --array=0-7 shard.sbatch grasps plan --lib lib --per-object 100
# runs `tograsp <args> --shard i/N` with i = SLURM_ARRAY_TASK_ID and N = SLURM_ARRAY_TASK_COUNT
# (or TOGRASP_SHARDS, which re-running one failed task needs: TOGRASP_SHARDS=8 sbatch --array=3
# ...). "{shard}" in the arguments becomes i, for an output folder per shard. TOGRASP names the
# binary (default: tograsp on the PATH); --threads follows SLURM_CPUS_PER_TASK unless given.
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?submit as a job array: sbatch --array=0-<N-1> shard.sbatch ...}"
shards=${TOGRASP_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?no SLURM_ARRAY_TASK_COUNT; set TOGRASP_SHARDS}}
args=()
for a in "$@"; do args+=("${a//\{shard\}/$SLURM_ARRAY_TASK_ID}"); done
threads=()
[[ -n ${SLURM_CPUS_PER_TASK:-} && " $* " != *" --threads "* ]] &&
  threads=(--threads "$SLURM_CPUS_PER_TASK")
exec "${TOGRASP:-tograsp}" "${threads[@]}" "${args[@]}" --shard "$SLURM_ARRAY_TASK_ID/$shards"
