#!/usr/bin/env python3
"""Does the geometry between the pads tell "held" beyond TOG-S? On `tograsp bench tog --study`.

For the on-task candidates of each view's oracle sample (candidates.jsonl: TOG-S's score, the
pose in the object frame, held in MuJoCo), features of the points between the gripper's fingers
are computed from the view's own points (views/*.xyz) or, with --lib, from 40 000 points drawn
on the true mesh (what a perfect sensor would see). A logistic regression of held on TOG-S's
logit plus a feature set is fitted with each object left out in turn, and each view's sample is
ranked by it: the share of views whose best-ranked on-task candidate held is the bound of "a
perfect TOG-T, then this stability ranking" (bench/rank_rules.py: TOG-S's ranking alone).

    bench/contact_probe.py STUDY_DIR [--lib LIB] [--opening 0.08 --finger-width 0.02 ...]
"""
import argparse
import collections
import json
import pathlib
import sys

import numpy as np
from sklearn.linear_model import LogisticRegression
from sklearn.metrics import roc_auc_score
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

SIDE = ("n", "width", "centre", "n_right", "n_left", "spread", "misalign", "cos_right", "cos_left")


def side_features(q, n, z_low, g, tol):
    """The points in the slab between the fingers from z_low to the fingertips (gripper frame:
    x closing, y along the finger's width, z the approach), and the contact sets: those within
    tol of the outermost point on each side."""
    sel = ((np.abs(q[:, 1]) <= g.finger_width / 2) & (q[:, 2] >= z_low) &
           (q[:, 2] <= g.pad_depth / 2) & (np.abs(q[:, 0]) < g.opening / 2))
    Q, M = q[sel], n[sel]
    if len(Q) == 0:
        return [0.0] * len(SIDE)
    right, left = Q[:, 0] > Q[:, 0].max() - tol, Q[:, 0] < Q[:, 0].min() + tol
    cr, cl = Q[right], Q[left]
    return [np.log1p(len(Q)), Q[:, 0].max() - Q[:, 0].min(), Q[:, 0].max() + Q[:, 0].min(),
            np.log1p(len(cr)), np.log1p(len(cl)),
            cr[:, 1:].std(0).sum() + cl[:, 1:].std(0).sum(),
            np.abs(cr[:, 1:].mean(0) - cl[:, 1:].mean(0)).sum(),
            np.abs(M[right, 0]).mean(), np.abs(M[left, 0]).mean()]


def features(points, normals, centroid, T, g, tol):
    R, t = T[:3, :3], T[:3, 3]
    q, n, c = (points - t) @ R, normals @ R, (centroid - t) @ R
    return (side_features(q, n, -g.pad_depth, g, tol) +
            side_features(q, n, -g.finger_length + g.pad_depth / 2, g, tol) +
            [abs(c[0]), abs(c[1]), c[2]])


NAMES = (["pad_" + s for s in SIDE] + ["finger_" + s for s in SIDE] +
         ["centroid_x", "centroid_y", "centroid_z"])
SETS = {"TOG-S": [], "+ pads": [n for n in NAMES if n.startswith("pad_")],
        "+ fingers": [n for n in NAMES if n.startswith("finger_")],
        "+ centroid": ["centroid_x", "centroid_y", "centroid_z"], "+ all": NAMES}


def mesh_points(lib, oid, rng, count=40000):
    import tograsp  # the Python module: PYTHONPATH=build/python
    m = tograsp.load_object(lib, oid)
    V, F = np.asarray(m.vertices), np.asarray(m.faces)
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    cross = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(cross, axis=1)
    f = rng.choice(len(F), count, p=area / area.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    P = a[f] + u[:, None] * (b[f] - a[f]) + v[:, None] * (c[f] - a[f])
    N = cross[f] / np.maximum(np.linalg.norm(cross[f], axis=1, keepdims=True), 1e-12)
    vol = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6  # signed tetrahedra: the solid's centroid
    return P, N, ((a + b + c) / 4 * vol[:, None]).sum(0) / vol.sum()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study", type=pathlib.Path, help="bench tog --study output folder")
    ap.add_argument("--lib", help="the library: features from its true meshes too")
    ap.add_argument("--opening", type=float, default=0.08)
    ap.add_argument("--finger-width", type=float, default=0.02)
    ap.add_argument("--finger-length", type=float, default=0.045)
    ap.add_argument("--pad-depth", type=float, default=0.015)
    ap.add_argument("--contact-tol", type=float, default=0.0015, help="m")
    ap.add_argument("--min-oracle", type=float, default=0.6)
    g = ap.parse_args()
    try:
        rows = [json.loads(l) for l in open(g.study / "candidates.jsonl")]
    except (OSError, ValueError) as e:
        sys.exit(f"contact_probe: {g.study / 'candidates.jsonl'}: {e}")
    # The headline's views: the (category, task) pairs whose sample held somewhere often enough.
    any_held = collections.defaultdict(dict)
    for r in rows:
        key = (r["object"], r["task"], r["view"])
        any_held[(r["category"], r["task"])][key] = any_held[(r["category"], r["task"])].get(
            key, False) or r["held"]
    headline = {k for k, v in any_held.items() if np.mean(list(v.values())) >= g.min_oracle}
    rows = [r for r in rows if r["on_task"] and (r["category"], r["task"]) in headline]
    if not rows or len({r["object"] for r in rows}) < 2 or len({r["held"] for r in rows}) < 2:
        sys.exit(f"contact_probe: {g.study}: on-task candidates of at least two objects, held "
                 "and not held, expected")
    rng = np.random.default_rng(1)
    sources = {"view": {}}
    if g.lib:
        sources["mesh"] = {}
    X = {s: [] for s in sources}
    for r in rows:
        T = np.array(r["T_object_gripper"]).reshape(4, 4)
        key = (r["object"], r["task"], r["view"])
        if key not in sources["view"]:
            f = g.study / "views" / f"{key[0]}_{key[1]}_{key[2]}.xyz"
            try:
                A = np.loadtxt(f, ndmin=2)
            except (OSError, ValueError) as e:
                sys.exit(f"contact_probe: {f}: {e}")
            if A.shape[1] != 6:
                sys.exit(f"contact_probe: {f}: x y z nx ny nz per line expected")
            sources["view"][key] = (A[:, :3], A[:, 3:], A[:, :3].mean(0))
        if g.lib and r["object"] not in sources["mesh"]:
            sources["mesh"][r["object"]] = mesh_points(g.lib, r["object"], rng)
        for s in sources:
            P, N, c = sources[s][key if s == "view" else r["object"]]
            X[s].append(features(P, N, c, T, g, g.contact_tol))
    p = np.clip([r["stability"] for r in rows], 1e-4, 1 - 1e-4)
    logit = np.log(p / (1 - p))[:, None]
    y = np.array([r["held"] for r in rows], int)
    objects = np.array([r["object"] for r in rows])
    views = collections.defaultdict(list)
    for i, r in enumerate(rows):
        views[(r["category"], r["task"], r["object"], r["view"])].append(i)
    pairs = sorted(headline)

    def loo(Z):
        score = np.zeros(len(y))
        for o in np.unique(objects):
            te = objects == o
            if len(set(y[~te])) < 2:
                score[te] = 0
                continue
            m = make_pipeline(StandardScaler(), LogisticRegression(C=1.0, max_iter=1000))
            score[te] = m.fit(Z[~te], y[~te]).decision_function(Z[te])
        return score

    def top1(score):
        per = collections.defaultdict(list)
        for (c, t, _, _), idx in views.items():
            per[(c, t)].append(y[idx[int(np.argmax(score[idx]))]])
        return [np.mean(per[k]) for k in pairs], np.mean([v for k in pairs for v in per[k]])

    print("| stability ranking | features from | " + " | ".join(f"{c} / {t}" for c, t in pairs) +
          " | all views | AUC |")
    print("|---" * (len(pairs) + 4) + "|")
    for s in sources:
        F = np.array(X[s])
        for label, names in SETS.items():
            if s == "mesh" and label == "TOG-S":
                continue
            Z = np.hstack([logit, F[:, [NAMES.index(n) for n in names]]])
            score = logit[:, 0] if label == "TOG-S" else loo(Z)
            per, total = top1(score)
            src = "" if label == "TOG-S" else s
            print(f"| {label} | {src} | " + " | ".join(f"{100 * v:.0f} %" for v in per) +
                  f" | {100 * total:.1f} % | {roc_auc_score(y, score):.3f} |")
    anyv = [np.mean([y[idx].max() for (c, t, _, _), idx in views.items() if (c, t) == k])
            for k in pairs]
    print("| any on-task candidate held | | " + " | ".join(f"{100 * v:.0f} %" for v in anyv) +
          f" | {100 * np.mean([y[i].max() for i in views.values()]):.1f} % | |")
    print(f"\n{len(rows)} on-task candidates, {len(views)} views, {len(np.unique(objects))} "
          "objects; each object's candidates scored by a model fitted without them")


if __name__ == "__main__":
    main()
