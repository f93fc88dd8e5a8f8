#!/usr/bin/env bash
# Same seed, same bytes: two runs with different thread counts, and a run interrupted then
# resumed, give identical libraries (settings files aside, which record the thread count).
set -euo pipefail
tograsp=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
q="--log-level warn --seed 7"
"$tograsp" $q --threads 1 objects generate --count 5 --out "$work/a"
"$tograsp" $q --threads 2 objects generate --count 5 --out "$work/b"
"$tograsp" $q --threads 2 objects generate --count 2 --out "$work/c"
"$tograsp" $q --threads 2 objects generate --count 5 --out "$work/c" --resume
for d in b c; do
  diff -r -x settings "$work/a" "$work/$d" > /dev/null || { echo "FAIL: $d differs from a"; exit 1; }
done
"$tograsp" --log-level warn --seed 8 objects generate --count 1 --category knife --out "$work/d"
if cmp -s "$work/a/knife/knife_0000/mesh.ply" "$work/d/knife/knife_0000/mesh.ply"; then
  echo "FAIL: another seed gave the same knife"; exit 1
fi
# Synthetic images: a run killed mid-way and resumed equals an uninterrupted one.
"$tograsp" $q objects generate --count 1 --out "$work/g"
"$tograsp" $q grasps plan --lib "$work/g" --per-object 2
s="synth generate --lib $work/g --grasps $work/g/grasps/realistic --count 96 --shard-size 4"
"$tograsp" $q $s --out "$work/s1"
"$tograsp" $q $s --out "$work/s2" &
pid=$!
sleep 0.4
kill -9 $pid 2>/dev/null || true
wait $pid 2>/dev/null || true
"$tograsp" $q $s --out "$work/s2" --resume
diff -r -x 'settings*' "$work/s1" "$work/s2" > /dev/null || { echo "FAIL: resumed dataset differs"; exit 1; }

echo "ok: identical libraries for 1 and 2 threads and after --resume; another seed differs;"
echo "ok: a killed and resumed synth run equals an uninterrupted one"
