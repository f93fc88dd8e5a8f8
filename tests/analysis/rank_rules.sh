#!/bin/bash
# analysis/rank_rules.py on hand-made views: where the paper's product and TOG-S's ranking choose
# different candidates, each rule is credited with its own choice only; and
# analysis/diagnose_study.py's shares on the same views.
set -euo pipefail
script=$1/rank_rules.py
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
row() {  # view task_score stability on_task held
  printf '{"object":"k","source":"procedural","category":"knife","task":"cut","view":%s,"task_score":%s,"truth_score":-1,"stability":%s,"on_task":%s,"held":%s}\n' "$@"
}
{
  # View 0: the product picks the first (0.9 x 0.6), TOG-S the second (0.55 x 0.9), which drops.
  row 0 0.9 0.6 true true
  row 0 0.55 0.9 true false
  # View 1: the product picks the first, off the task's parts; TOG-S the second, held.
  row 1 0.95 0.7 false false
  row 1 0.6 0.95 true true
  # View 2: nothing valid (stability below 0.5), though the oracle holds one.
  row 2 0.9 0.3 true true
} > "$work/c.jsonl"
out=$(python3 "$script" "$work/c.jsonl")
expect() {
  grep -qF -- "$1" <<< "$out" || { echo "FAIL: no row '$1' in:"; echo "$out"; exit 1; }
}
expect "| oracle (sample) | 100 % | 100 % | 44–100 % |"
expect "| ours product (paper) | 33 % | 33 % |"
expect "| ours gated: stability | 33 % | 33 % |"
expect "| ours task >= 0.7, stability | 33 % | 33 % |"  # view 1: only the off-task one passes
expect "| ours task >= 0.6, stability | 67 % | 67 % |"  # views 0 and 1
expect "| stability alone | 33 % | 33 % |"
# With poses: the product's pick (0.9 x 0.9) has a neighbour 3 mm away that TOG-S rates 0.1,
# so the neighbourhood's mean (0.5) ranks the far candidate (0.8 x 0.8), which holds, first.
posed() {  # task_score stability held x
  printf '{"object":"k","source":"procedural","category":"knife","task":"cut","view":0,"task_score":%s,"truth_score":-1,"stability":%s,"on_task":true,"held":%s,"T_object_gripper":[1,0,0,%s,0,1,0,0,0,0,1,0,0,0,0,1]}\n' "$@"
}
{ posed 0.9 0.9 false 0; posed 0.55 0.1 false 0.003; posed 0.8 0.8 true 0.1; } > "$work/p.jsonl"
out=$(python3 "$script" "$work/p.jsonl")
expect "| ours product (paper) | 0 % | 0 % |"
expect "| ours product, TOG-S over neighbours | 100 % | 100 % |"
printf 'not json\n' > "$work/bad.jsonl"
if python3 "$script" "$work/bad.jsonl" 2> "$work/err"; then echo "FAIL: bad file accepted"; exit 1; fi
grep -q "expected candidates.jsonl" "$work/err" || { echo "FAIL: message"; cat "$work/err"; exit 1; }
# 4 of 5 candidates on the task's parts; TOG-T >= 0.5 on all 5; held: 3 of the 4 on them,
# TOG-S >= 0.9: the two at 0.9 and 0.95 (one held).
diag=$(python3 "$1/diagnose_study.py" "$work/c.jsonl")
grep -qF "| procedural | knife | cut | 80 % (5) | 80 % (5) | – | 75 % (4) | 67 % (3) | 50 % (2) |" \
  <<< "$diag" || { echo "FAIL: diagnosis"; echo "$diag"; exit 1; }
if python3 "$1/diagnose_study.py" "$work/bad.jsonl" 2> /dev/null; then
  echo "FAIL: diagnosis of a bad file"; exit 1
fi
echo "ok: rules credited with their own choices; the diagnosis's shares; bad files refused"
