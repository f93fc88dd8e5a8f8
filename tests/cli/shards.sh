#!/usr/bin/env bash
# Sharded stages (docs/scale.md): for grasps plan, stability label and synth generate (HOPS and
# activity sets), two shards in one shared folder and two shards in separate folders merged
# with `tograsp merge` give the unsharded run's outputs byte for byte; a re-run of one shard
# reproduces it byte for byte.
set -euo pipefail
tograsp=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
q="--log-level warn --seed 3 --threads 2"
cd "$work"
"$tograsp" $q objects generate --count 2 --out lib

same() {  # same() A B: every output of A is in B with the same bytes (logs and records aside)
  diff -r -x 'settings-*' -x 'summary-*' -x '*.stats.json' -x parts "$1" "$2" > /dev/null ||
    { echo "FAIL: $2 differs from $1"; diff -rq -x parts "$1" "$2" | head; exit 1; }
}
check() {  # check NAME "COMMAND WITHOUT --out" : one run, shared folder, separate folders
  local name=$1 cmd=$2
  "$tograsp" $q $cmd --out "$name-one"
  for i in 0 1; do "$tograsp" $q $cmd --shard $i/2 --out "$name-shared"; done
  "$tograsp" $q merge "$name-shared" | grep -q "2 shards of .* complete in" ||
    { echo "FAIL: $name: in-place merge"; exit 1; }
  for i in 0 1; do "$tograsp" $q $cmd --shard $i/2 --out "$name-$i"; done
  "$tograsp" $q merge "$name-0" "$name-1" --out "$name-merged" > /dev/null
  same "$name-one" "$name-shared"
  same "$name-one" "$name-merged"
  "$tograsp" $q $cmd --shard 1/2 --out "$name-again"
  diff -r -x 'settings-*' -x '*.stats.json' -x 'summary-*' "$name-1" "$name-again" > /dev/null ||
    { echo "FAIL: $name: a re-run of shard 1/2 differs"; exit 1; }
}
check plan "grasps plan --lib lib --per-object 1"
for t in pour cut stir; do
  "$tograsp" $q grasps plan --lib lib --task $t --split test --per-object 1
done
check synth "synth generate --lib lib --grasps plan-one --count 20 --shard-size 4 --image-size 32 --crop-size 16"
check act "synth generate --lib lib --grasps lib/grasps --activity --count 12 --shard-size 4 --image-size 32 --crop-size 16"
[[ -s act-merged/labels.txt && -s act-merged/ground_truth.jsonl ]] ||
  { echo "FAIL: the merged activity set has no root label file"; exit 1; }

# stability label writes into <lib>/stability: one library per run, shared or per shard.
for d in one shared part0 part1 again; do cp -r lib "st-$d"; done
st="stability label --per-object 2"
"$tograsp" $q $st --lib st-one > /dev/null
for i in 0 1; do "$tograsp" $q $st --lib st-shared --shard $i/2 > /dev/null; done
"$tograsp" $q merge st-shared/stability > /dev/null
for i in 0 1; do "$tograsp" $q $st --lib st-part$i --shard $i/2 > /dev/null; done
"$tograsp" $q merge st-part0/stability st-part1/stability --out st-merged > /dev/null
same st-one/stability st-shared/stability
same st-one/stability st-merged
"$tograsp" $q $st --lib st-again --shard 1/2 > /dev/null
same st-part1/stability st-again/stability
echo "ok: grasps plan, synth generate (HOPS and activity), stability label: shards = one run," \
  "shared or merged; a re-run of a shard is byte for byte the same"
