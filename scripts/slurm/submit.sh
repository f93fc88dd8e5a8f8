#!/usr/bin/env bash
# Submits a sharded tograsp stage to Slurm as a job array of N shards, and a merge job that
# runs once every shard has succeeded (docs/scale.md):
#   submit.sh --shards N --merge FOLDER [--into NEW] [--sbatch "OPTIONS"] [--wait] -- ARGS...
# FOLDER is where the shards write (their --out, or <lib>/stability); with "{shard}" in it and
# in ARGS each shard writes its own folder, and --into names the folder they are merged into.
# --wait returns when the merge has ended, non-zero unless it completed. Prints the job ids.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
usage() { sed -n '2,8p' "$0" >&2; exit 2; }
shards="" merge="" into="" sbatch_opts="" wait=()
while (($#)); do
  case $1 in
    --shards) shards=$2; shift 2 ;;
    --merge) merge=$2; shift 2 ;;
    --into) into=$2; shift 2 ;;
    --sbatch) sbatch_opts=$2; shift 2 ;;
    --wait) wait=(--wait); shift ;;
    --) shift; break ;;
    *) usage ;;
  esac
done
[[ $shards =~ ^[1-9][0-9]*$ && -n $merge && $# -gt 0 ]] || usage
if [[ $merge == *"{shard}"* && -z $into ]]; then
  echo "submit.sh: --merge with {shard} needs --into (the folder the shards are merged into)" >&2
  exit 2
fi
folders=()
if [[ $merge == *"{shard}"* ]]; then
  for ((i = 0; i < shards; i++)); do folders+=("${merge//\{shard\}/$i}"); done
else
  folders=("$merge")
fi
[[ -n $into ]] && folders+=(--out "$into")
# shellcheck disable=SC2086  # the sbatch options are words
array=$(sbatch --parsable $sbatch_opts --array="0-$((shards - 1))" \
  --export="ALL,TOGRASP_SHARDS=$shards" "$here/shard.sbatch" "$@")
array=${array%%;*}
# shellcheck disable=SC2086
merge_job=$(sbatch --parsable $sbatch_opts "${wait[@]}" --dependency="afterok:$array" \
  --kill-on-invalid-dep=yes "$here/merge.sbatch" "${folders[@]}")
merge_job=${merge_job%%;*}
echo "shards: job $array, merge: job $merge_job"
if ((${#wait[@]})); then
  # sbatch --wait ends with status 0 when the merge was cancelled because a shard failed.
  state=$(scontrol show job "$merge_job" 2> /dev/null | grep -o 'JobState=[A-Z_]*' || true)
  [[ $state == JobState=COMPLETED ]] || { echo "submit.sh: merge job $merge_job: $state" >&2; exit 1; }
fi
