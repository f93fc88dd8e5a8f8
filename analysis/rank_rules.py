#!/usr/bin/env python3
"""Ranking rules compared offline on `tograsp bench tog --study` output (candidates.jsonl).

Each view's oracle sample (up to 200 feasible candidates, each scored by TOG-T and TOG-S and
lifted in MuJoCo when its fingers are on the task's parts) is ranked by every rule below; a
rule succeeds on a view when its best valid candidate is on the task's parts and held. The
sample is a part of the view's candidates, so the figures approximate the benchmark's: the
paper's rule here is to be read beside `ours` in execution.md.

    analysis/rank_rules.py OUT/candidates.jsonl [--min-oracle 0.6] [--stability-weight 6.70]
"""
import argparse
import collections
import math

from study import headline, read_views


def wilson(k, n):
    if n == 0:
        return 0.0, 1.0
    z, p = 1.96, k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def calibrated(p, weight):
    """A probability from a network trained with positives weighted by `weight`: its odds / weight."""
    return p / (p + weight * (1 - p)) if p < 1 else 1.0


def rules(task_key, weight, poses):
    """name -> (valid(c), score(c)); task_key picks the TOG-T (task_score or truth_score); with
    poses, the candidates carry stability_near (smooth_stability)."""
    t = lambda c: c[task_key]
    both = lambda c: t(c) >= 0.5 and c["stability"] >= 0.5
    out = {
        "product (paper)": (both, lambda c: t(c) * c["stability"]),
        "product, TOG-S calibrated": (both, lambda c: t(c) * calibrated(c["stability"], weight)),
        "product, TOG-S calibrated, its threshold too": (
            lambda c: t(c) >= 0.5 and calibrated(c["stability"], weight) >= 0.5,
            lambda c: t(c) * calibrated(c["stability"], weight)),
        "gated: stability": (both, lambda c: c["stability"]),
    }
    for a in (0.25, 0.5, 2.0):
        out[f"task^{a:g} x stability"] = (both, lambda c, a=a: t(c) ** a * c["stability"])
    for tau in (0.6, 0.7):
        out[f"task >= {tau:g}, stability"] = (
            lambda c, tau=tau: t(c) >= tau and c["stability"] >= 0.5,
            lambda c: c["stability"],
        )
    if poses:
        out["product, TOG-S over neighbours"] = (both, lambda c: t(c) * c["stability_near"])
    return out


def smooth_stability(cs, radius=0.005, angle_deg=20.0):
    """Each candidate's TOG-S averaged over the view's candidates whose TCPs lie within `radius`
    (m) and whose approach axes within `angle_deg` of its own (itself included): a ranking that
    trusts a region of good scores over one lucky score."""
    poses = [(c["T_object_gripper"][3::4][:3], c["T_object_gripper"][2::4][:3]) for c in cs]
    cos = math.cos(math.radians(angle_deg))
    for c, (p, z) in zip(cs, poses):
        near = [o["stability"] for o, (q, w) in zip(cs, poses)
                if math.dist(p, q) <= radius and abs(sum(a * b for a, b in zip(z, w))) >= cos]
        c["stability_near"] = sum(near) / len(near)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("candidates")
    ap.add_argument("--min-oracle", type=float, default=0.6,
                    help="headline: tasks whose sample oracle reaches this share")
    ap.add_argument("--stability-weight", type=float, default=6.70,
                    help="TOG-S's weight on positives in training (MODELS.md: 6.70 for togs/, "
                         "5.51 for togs-robotiq-2f-140/)")
    args = ap.parse_args()
    views = read_views(args.candidates)
    truth = all(c["truth_score"] >= 0 for cs in views.values() for c in cs)
    poses = all("T_object_gripper" in c for cs in views.values() for c in cs)
    if poses:  # candidates.jsonl since 2026-12-23 holds each candidate's pose
        for cs in views.values():
            smooth_stability(cs)
    methods = {
        "stability alone": (lambda c: c["stability"] >= 0.5, lambda c: c["stability"]),
        # The bound of any TOG-T: exactly the candidates on the task's parts, ranked by TOG-S.
        "a perfect TOG-T, then TOG-S": (lambda c: c["on_task"] and c["stability"] >= 0.5,
                                        lambda c: c["stability"]),
    }
    for name, key, used in (("ours", "task_score", True), ("truth", "truth_score", truth)):
        if used:
            methods.update({f"{name} {k}": v
                            for k, v in rules(key, args.stability_weight, poses).items()})

    wins = collections.defaultdict(lambda: collections.Counter())  # task -> rule -> successes
    count = collections.Counter()
    for key, cs in views.items():
        task = key[:3]
        count[task] += 1
        wins[task]["oracle (sample)"] += any(c["on_task"] and c["held"] for c in cs)
        for name, (valid, score) in methods.items():
            ok = [c for c in cs if valid(c)]
            if ok:
                best = max(ok, key=score)
                wins[task][name] += best["on_task"] and best["held"]
    head = headline(views, args.min_oracle)
    names = ["oracle (sample)"] + list(methods)
    for source in sorted({t[0] for t in count}):
        tasks = sorted(t for t in head if t[0] == source)
        print(f"\n{source}: headline {', '.join(t[1] + '/' + t[2] for t in tasks)}\n")
        print("| rule | " + " | ".join(t[1] + "/" + t[2] for t in tasks) + " | headline | 95 % |")
        print("|---|" + "---|" * (len(tasks) + 2))
        n = sum(count[t] for t in tasks)
        for name in names:
            k = sum(wins[t][name] for t in tasks)
            lo, hi = wilson(k, n)
            cells = " | ".join(f"{100 * wins[t][name] / count[t]:.0f} %" for t in tasks)
            print(f"| {name} | {cells} | {100 * k / max(1, n):.0f} % | "
                  f"{100 * lo:.0f}–{100 * hi:.0f} % |")


if __name__ == "__main__":
    main()
