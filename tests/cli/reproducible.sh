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
echo "ok: identical libraries for 1 and 2 threads and after --resume; another seed differs"
