#!/bin/bash
# analysis/robust_labels.py on hand-made labels: a rating that orders the candidates as their
# held_share does has Spearman 1 and AUC 1; a constant one, AUC 0.5.
set -euo pipefail
script=$1/robust_labels.py
py=${2:-python3}  # one with numpy (CMake's Python_EXECUTABLE)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/knife"
row() {  # held_share stable antipodal analytic
  printf '{"view":0,"grasp":{},"stable":%s,"outcome":"held","antipodal":%s,"held_share":%s,"trials":4,"analytic":%s}\n' "$2" "$3" "$1" "$4"
}
{
  row 1.0 true true 0.9
  row 0.75 true true 0.6
  row 0.25 false true 0.3
  row 0.0 false true 0.1
} > "$work/knife/k1.jsonl"
out=$("$py" "$script" "$work")
expect() {
  grep -qF -- "$1" <<< "$out" || { echo "FAIL: no row '$1' in:"; echo "$out"; exit 1; }
}
# 2 of 4 robust; the single trial splits them as held_share does (AUC 1), the antipodal test
# is the same for all (AUC 0.5), the analytic rating orders them exactly (Spearman 1).
expect "| knife | 4 | 4 | 50 % | 0.50 | 0.89 / 1.00 | nan / 0.50 | 1.00 / 1.00 | 0.88 |"
echo '{"view":0,"stable":true}' > "$work/knife/k2.jsonl"
if "$py" "$script" "$work" 2>/dev/null; then echo "FAIL: accepted a label without held_share"; exit 1; fi
echo ok
