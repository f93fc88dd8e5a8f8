#!/usr/bin/env python3
"""How repeatable a MuJoCo lift label is: stability labels of a library re-run with the gripper
moved by a small random offset (and turn), through the Python module's `tograsp.lift`.

Per category: of the labels that held, the share that holds again; of those that slipped or
dropped, the share that now holds. Markdown on stdout.

    PYTHONPATH=build/python analysis/label_noise.py LIB [--shift-mm 0.1] [--turn-deg 0]
        [--objects 12] [--per-object 4] [--trials 4] [--seed 0]
"""
import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

import tograsp


def turned(R, rng, deg):
    """R turned by `deg` about a random axis."""
    k = rng.normal(size=3)
    k /= np.linalg.norm(k)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    a = math.radians(deg)
    return (np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K) @ R


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("lib", type=Path)
    ap.add_argument("--shift-mm", type=float, default=0.1)
    ap.add_argument("--turn-deg", type=float, default=0.0)
    ap.add_argument("--objects", type=int, default=12, help="labelled objects per category")
    ap.add_argument("--per-object", type=int, default=4, help="held and not-held labels each")
    ap.add_argument("--trials", type=int, default=4, help="perturbed lifts per label")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    labels_dir = args.lib / "stability"
    if not labels_dir.is_dir():
        sys.exit(f"{labels_dir}: expected the stability labels of `tograsp stability label`")
    rng = np.random.default_rng(args.seed)
    print(f"| category | held labels | held again | slipped or dropped | held now |\n|---|---|---|---|---|")
    for cat_dir in sorted(p for p in labels_dir.iterdir() if p.is_dir() and p.name != "parts"):
        again = [0, 0]
        now = [0, 0]
        for f in sorted(cat_dir.glob("*.jsonl"))[: args.objects]:
            mesh = tograsp.load_object(args.lib, f.stem)
            labels = [json.loads(line) for line in f.read_text().splitlines()]
            held = [l for l in labels if l["stable"]][: args.per_object]
            fell = [l for l in labels if l["outcome"] in ("slipped", "dropped")][: args.per_object]
            for l, count in [(l, again) for l in held] + [(l, now) for l in fell]:
                T0 = np.array(l["T_object_gripper"])
                for _ in range(args.trials):
                    T = T0.copy()
                    T[:3, 3] += rng.normal(size=3) * args.shift_mm * 1e-3
                    if args.turn_deg > 0:
                        T[:3, :3] = turned(T[:3, :3], rng, args.turn_deg)
                    count[0] += 1
                    count[1] += tograsp.lift(mesh, T)["stable"]
        pct = lambda c: f"{100 * c[1] / c[0]:.0f} % ({c[1]}/{c[0]})" if c[0] else "–"
        print(f"| {cat_dir.name} | {again[0] // max(1, args.trials)} | {pct(again)} | "
              f"{now[0] // max(1, args.trials)} | {pct(now)} |")


if __name__ == "__main__":
    main()
