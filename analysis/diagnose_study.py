#!/usr/bin/env python3
"""Which network a task's choice fails on, from `tograsp bench tog --study` (candidates.jsonl):
per (source, category, task), the share of candidates on the task's parts among those each
TOG-T calls suitable (>= 0.5), and the share held among the on-task ones TOG-S rates >= 0.5
and >= 0.9; and each network's AUC on these views' candidates (TOG-T: on the task's parts or
not; TOG-S: held or not, among the on-task ones). Markdown on stdout.

    analysis/diagnose_study.py OUT/candidates.jsonl
"""
import collections
import sys

from study import read_views


def share(items, test):
    items = list(items)
    return f"{100 * sum(map(test, items)) / len(items):.0f} % ({len(items)})" if items else "–"


def auc(items, score, label):
    """Mann-Whitney AUC of score for label, ties half; "–" without both classes."""
    pos = sorted(score(c) for c in items if label(c))
    neg = sorted(score(c) for c in items if not label(c))
    if not pos or not neg:
        return "–"
    wins, lo, hi = 0.0, 0, 0
    for p in pos:
        while lo < len(neg) and neg[lo] < p:
            lo += 1
        hi = max(hi, lo)
        while hi < len(neg) and neg[hi] == p:
            hi += 1
        wins += lo + 0.5 * (hi - lo)
    return f"{wins / (len(pos) * len(neg)):.2f}"


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: diagnose_study.py candidates.jsonl")
    tasks = collections.defaultdict(list)
    for key, cs in read_views(sys.argv[1]).items():
        tasks[key[:3]] += cs
    print("| objects | category | task | on the task's parts: all | TOG-T >= 0.5 | "
          "truth TOG-T >= 0.5 | held when on them: all | TOG-S >= 0.5 | TOG-S >= 0.9 | "
          "TOG-T AUC | TOG-S AUC |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    on = lambda c: c["on_task"]
    held = lambda c: c["held"]
    for (source, cat, task), cs in sorted(tasks.items()):
        o = [c for c in cs if c["on_task"]]
        print(f"| {source} | {cat} | {task} | {share(cs, on)} | "
              f"{share((c for c in cs if c['task_score'] >= 0.5), on)} | "
              f"{share((c for c in cs if c['truth_score'] >= 0.5), on)} | {share(o, held)} | "
              f"{share((c for c in o if c['stability'] >= 0.5), held)} | "
              f"{share((c for c in o if c['stability'] >= 0.9), held)} | "
              f"{auc(cs, lambda c: c['task_score'], on)} | "
              f"{auc(o, lambda c: c['stability'], held)} |")


if __name__ == "__main__":
    main()
