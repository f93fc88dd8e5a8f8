#!/usr/bin/env python3
"""Does a cheap label rank grasps as repeated MuJoCo trials under the execution error do?

Reads view stability labels made with `tograsp stability views --trials K` (each candidate's
`held_share` over K executions under configs/execution.yaml, its single trial at the chosen
pose `stable`, the analytic test there `antipodal`, and the analytic robust rating on the same
draws `analytic`). Per category and overall: Spearman's rank correlation of each cheap label
with `held_share`, and its ROC AUC for a robust grasp (held_share >= --robust). Markdown on
stdout.

    analysis/robust_labels.py LIB/stability-views [--robust 0.5]
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np


def ranks(x):
    """Average ranks (ties share theirs), 1-based."""
    x = np.asarray(x, dtype=float)
    order = np.argsort(x, kind="mergesort")
    r = np.empty(len(x))
    i = 0
    while i < len(x):
        j = i
        while j + 1 < len(x) and x[order[j + 1]] == x[order[i]]:
            j += 1
        r[order[i:j + 1]] = (i + j) / 2 + 1
        i = j + 1
    return r


def spearman(a, b):
    ra, rb = ranks(a), ranks(b)
    if ra.std() == 0 or rb.std() == 0:
        return float("nan")
    return float(np.corrcoef(ra, rb)[0, 1])


def auc(score, positive):
    """Probability that a positive outscores a negative (ties count half)."""
    positive = np.asarray(positive, dtype=bool)
    n_pos, n_neg = positive.sum(), (~positive).sum()
    if n_pos == 0 or n_neg == 0:
        return float("nan")
    r = ranks(score)
    return float((r[positive].sum() - n_pos * (n_pos + 1) / 2) / (n_pos * n_neg))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("labels", type=Path, help="a stability-views folder")
    ap.add_argument("--robust", type=float, default=0.5, help="held_share of a robust grasp")
    args = ap.parse_args()
    rows = {}
    for f in sorted(args.labels.glob("*/*.jsonl")):
        for line in f.read_text().splitlines():
            r = json.loads(line)
            if "held_share" not in r:
                sys.exit(f"{f}: held_share: expected labels made with stability views --trials")
            rows.setdefault(f.parent.name, []).append(r)
    if not rows:
        sys.exit(f"{args.labels}: expected <category>/<object>.jsonl view labels")
    print(f"Robust labels in `{args.labels}`: Spearman with held_share, and AUC for a robust "
          f"grasp (held_share >= {args.robust}).\n")
    print("| category | candidates | trials each | robust | mean held_share | single trial: "
          "Spearman / AUC | antipodal: Spearman / AUC | analytic robust: Spearman / AUC | "
          "held_share when the single trial held |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in sorted(rows) + ["all"]:
        rs = sum(rows.values(), []) if name == "all" else rows[name]
        share = np.array([r["held_share"] for r in rs])
        robust = share >= args.robust
        single = np.array([float(r["stable"]) for r in rs])
        anti = np.array([float(r["antipodal"]) for r in rs])
        ana = np.array([r["analytic"] for r in rs])
        cells = [f"{spearman(x, share):.2f} / {auc(x, robust):.2f}" for x in (single, anti, ana)]
        held = share[single == 1]
        print(f"| {name} | {len(rs)} | {rs[0]['trials']} | {100 * robust.mean():.0f} % | "
              f"{share.mean():.2f} | " + " | ".join(cells) +
              f" | {held.mean() if len(held) else float('nan'):.2f} |")


if __name__ == "__main__":
    main()
