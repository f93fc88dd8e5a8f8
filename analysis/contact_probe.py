#!/usr/bin/env python3
"""Does the geometry between the pads tell "held" beyond TOG-S? On `tograsp bench tog --study`.

For the on-task candidates of each view's oracle sample (candidates.jsonl: TOG-S's score, the
pose in the object frame, held in MuJoCo), features of the points between the gripper's fingers
are computed from the view's own points (views/*.xyz) or, with --lib, from 40 000 points drawn
on the true mesh (what a perfect sensor would see). A logistic regression of held on TOG-S's
logit plus a feature set is fitted with each object left out in turn, and each view's sample is
ranked by it (the procedural objects' headline tasks): the share of views whose best-ranked on-task candidate held is the bound of "a
perfect TOG-T, then this stability ranking" (analysis/rank_rules.py: TOG-S's ranking alone).

    analysis/contact_probe.py STUDY_DIR [--lib LIB] [--opening 0.08 --finger-width 0.02 ...]
"""
import argparse
import collections
import pathlib
import sys

import numpy as np
from sklearn.linear_model import LogisticRegression
from sklearn.metrics import roc_auc_score
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from study import headline, read_views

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
SETS = {"+ pads": [n for n in NAMES if n.startswith("pad_")],
        "+ fingers": [n for n in NAMES if n.startswith("finger_")],
        "+ centroid": ["centroid_x", "centroid_y", "centroid_z"], "+ all": NAMES}


def mesh_points(lib, oid):
    """40 000 points on a library object's true mesh (the project's sampler), their normals, and
    the solid's centroid (signed tetrahedra)."""
    import tograsp  # the Python module: PYTHONPATH=build/python
    m = tograsp.load_object(lib, oid)
    P, N = tograsp.sample_surface(m, 40000, seed=1)
    V, F = np.asarray(m.vertices), np.asarray(m.faces)
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    vol = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6
    return P, N, ((a + b + c) / 4 * vol[:, None]).sum(0) / vol.sum()


def view_points(study, key):
    """A studied view's points, normals and their centroid (views/<object>_<task>_<view>.xyz)."""
    f = study / "views" / f"{key[3]}_{key[2]}_{key[4]}.xyz"
    try:
        A = np.loadtxt(f, ndmin=2)
    except (OSError, ValueError) as e:
        sys.exit(f"contact_probe: {f}: {e}")
    if A.shape[1] != 6:
        sys.exit(f"contact_probe: {f}: x y z nx ny nz per line expected")
    return A[:, :3], A[:, 3:], A[:, :3].mean(0)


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
    views = read_views(g.study / "candidates.jsonl")
    # The procedural headline's views, each kept with its on-task candidates.
    head = headline(views, g.min_oracle)
    views = {k: [c for c in cs if c["on_task"]] for k, cs in views.items()
             if k[0] == "procedural" and k[:3] in head}
    views = {k: cs for k, cs in views.items() if cs}
    rows = [c for cs in views.values() for c in cs]
    if len({c["object"] for c in rows}) < 2 or len({c["held"] for c in rows}) < 2:
        sys.exit(f"contact_probe: {g.study}: on-task candidates of at least two objects, held "
                 "and not held, expected")
    X = {"view": []}
    if g.lib:
        X["mesh"] = []
    meshes = {}
    for key, cs in views.items():
        clouds = {"view": view_points(g.study, key)}
        if g.lib:
            if key[3] not in meshes:
                meshes[key[3]] = mesh_points(g.lib, key[3])
            clouds["mesh"] = meshes[key[3]]
        for c in cs:
            T = np.array(c["T_object_gripper"]).reshape(4, 4)
            for s, (P, N, centroid) in clouds.items():
                X[s].append(features(P, N, centroid, T, g, g.contact_tol))
    p = np.clip([c["stability"] for c in rows], 1e-4, 1 - 1e-4)
    logit = np.log(p / (1 - p))
    y = np.array([c["held"] for c in rows], int)
    objects = np.array([c["object"] for c in rows])
    index, start = [], 0  # each view's rows
    for cs in views.values():
        index.append(np.arange(start, start + len(cs)))
        start += len(cs)
    pairs = sorted(k[1:3] for k in head if k[0] == "procedural")

    def loo(Z):
        score = np.zeros(len(y))
        for o in np.unique(objects):
            te = objects == o
            if len(set(y[~te])) < 2:
                continue
            m = make_pipeline(StandardScaler(), LogisticRegression(C=1.0, max_iter=1000))
            score[te] = m.fit(Z[~te], y[~te]).decision_function(Z[te])
        return score

    def row(label, source, pick):
        """A table row: per headline task and over all views, the share whose pick(view) held."""
        per = collections.defaultdict(list)
        for key, idx in zip(views, index):
            per[key[1:3]].append(pick(idx))
        cells = " | ".join(f"{100 * np.mean(per[k]):.0f} %" for k in pairs)
        every = np.mean([v for k in pairs for v in per[k]])
        return f"| {label} | {source}{' ' if source else ''}| {cells} | {100 * every:.1f} % |"

    print("| stability ranking | features from | " + " | ".join(f"{c} / {t}" for c, t in pairs) +
          " | all views | AUC |")
    print("|---" * (len(pairs) + 4) + "|")
    top = lambda score: lambda idx: y[idx[int(np.argmax(score[idx]))]]
    print(row("TOG-S", "", top(logit)) + f" {roc_auc_score(y, logit):.3f} |")
    for s, F in X.items():
        F = np.array(F)
        for label, names in SETS.items():
            score = loo(np.c_[logit, F[:, [NAMES.index(n) for n in names]]])
            print(row(label, s, top(score)) + f" {roc_auc_score(y, score):.3f} |")
    print(row("any on-task candidate held", "", lambda idx: y[idx].max()) + " |")
    print(f"\n{len(rows)} on-task candidates, {len(views)} views, {len(np.unique(objects))} "
          "objects; each object's candidates scored by a model fitted without them")


if __name__ == "__main__":
    main()
