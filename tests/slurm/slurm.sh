#!/usr/bin/env bash
# scripts/slurm on a real (single-node) Slurm started by cluster.sh: a 2-task array of grasps
# plan into a shared folder, merged in place, and of synth generate into a folder per shard,
# merged into a new one, both equal to the unsharded run; a failing shard cancels the merge;
# train.sbatch runs togs train as 2 ranks over srun, with the losses of one process.
set -euo pipefail
tograsp=$1
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
work=$(mktemp -d)
trap 'bash "$src/tests/slurm/cluster.sh" stop "$work/cluster"; rm -rf "$work"' EXIT
rc=0
conf=$(bash "$src/tests/slurm/cluster.sh" start "$work/cluster") || rc=$?
((rc == 0)) || exit $rc
export SLURM_CONF=$conf TOGRASP=$tograsp
cd "$work"
submit=$src/scripts/slurm/submit.sh
q="--log-level warn --seed 4"
fail() { echo "FAIL: $*"; tail -n 5 tograsp-*.out 2> /dev/null; exit 1; }
same() {
  diff -r -x 'settings-*' -x '*.stats.json' -x parts "$1" "$2" > /dev/null || fail "$2 differs from $1"
}

"$tograsp" $q objects generate --count 2 --out lib
"$tograsp" $q grasps plan --lib lib --per-object 1 --out plan-one
"$submit" --shards 2 --merge plan --wait -- $q grasps plan --lib lib --per-object 1 --out plan \
  > /dev/null || fail "the grasps plan array or its merge"
[[ -f plan/parts/grasps-plan-0of2.json && -f plan/parts/grasps-plan-1of2.json ]] ||
  fail "no shard records"
grep -q '"shards": 2' plan/parts/grasps-plan-merged.json || fail "no in-place merge record"
same plan-one plan

s="synth generate --lib lib --grasps plan-one --count 16 --shard-size 4 --image-size 32 --crop-size 16"
"$tograsp" $q $s --out synth-one
"$submit" --shards 2 --merge 'synth-{shard}' --into synth --wait -- $q $s --out 'synth-{shard}' \
  > /dev/null || fail "the synth generate array or its merge"
[[ -d synth-0/shards && -d synth-1/shards ]] || fail "no folder per shard"
same synth-one synth

if "$submit" --shards 2 --merge bad --wait -- $q grasps plan --lib nolib --out bad \
  > /dev/null 2>&1; then
  fail "a failed array still merged"
fi
[[ ! -e bad/parts ]] || fail "a failed shard left a record"

"$tograsp" $q stability label --lib lib --per-object 4 > /dev/null
t="togs train --lib lib --epochs 2 --batch 8 --voxel-dropout 0"
"$tograsp" $q --threads 1 $t --out togs-one > /dev/null 2>&1
MASTER_PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])') \
  sbatch --wait --ntasks=2 --cpus-per-task=1 -o train.out "$src/scripts/slurm/train.sbatch" \
  $q $t --out togs-two > /dev/null || { cat train.out; fail "train.sbatch"; }
python3 - togs-one/metrics.jsonl togs-two/metrics.jsonl <<'P' || fail "2 ranks differ from 1"
import json, sys
a, b = ([json.loads(l) for l in open(f)] for f in sys.argv[1:])
assert len(a) == len(b) == 2, (len(a), len(b))
for x, y in zip(a, b):
    assert abs(x["train_loss"] - y["train_loss"]) < 1e-4, (x, y)
P
echo "ok: Slurm arrays = unsharded runs (shared folder, folder per shard), a failed shard" \
  "cancels the merge, 2 ranks under srun train as 1 process"
