#!/usr/bin/python3
"""Whether a learned merge of adjacent segments after segment() brings the segment counts to the
humans' without costing Rand index (issue 16, item 2).

For every model, segment() (today's defaults, the merge off) runs with H from the fold model
that did not see it; every boundary between two adjacent segments gets the features of segment_merging.h
(_native.segmentation_boundaries) and a label from the humans: the length-weighted fraction of
its edges with both ends within NEAR_HOPS rings of a human cut, averaged over the model's human
segmentations (soft label, 0 .. 1). A logistic regression (loop_score_experiment.fit_logistic)
learns it. The merge (_native.segmentation_boundary_merges) runs greedily, weakest boundary first,
the merged segment's boundaries scored again; its full sequence is computed once per model and
fit, and a threshold t keeps the merges before the first with p >= t.

Fold discipline as bench/loop_score_experiment.py: a chosen-on model (5-fold CV on the 95 models
outside bench/internal_test_models.txt, partition seeds 0, 1, 2) is merged with a fit on the
other 4 folds of the same seed; the 19 untouched models with H from internal95_T50.json and a
fit on all 95 models of the three seeds pooled. Prints, per threshold, the chosen-on 1 - RI per
seed and their mean, the untouched 1 - RI, segments per model ours / humans, and categories
outside 1.3x the humans' mean (chosen-on over the three seeds, and untouched); prints the
pooled fit's constants for native/src/segment_merging.cpp.

segment() runs with merge_weak_boundaries off (the merge's input). Besides the humans' agreement,
each boundary carries the change of 1 - RI when its two segments alone are merged (--label ri:
"merging hurts", both: the mean of the two labels). --features takes several column sets
separated by / (FEATURE_NAMES; default the shipped score's ten), each fitted and scored in turn.

Usage: bench/segment_merge_experiment.py --model-dir /tmp/gen-models --cache /tmp/gen-cache
    [--work /tmp/segcount/merge.pkl] [--seeds 0,1,2] [--thresholds 0,0.1,...]
    [--features 0,1,../0,1,..] [--label near,ri,both] [--per-category] [--per-model PREFIX]
"""

import argparse
import os
import pickle
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_learning_cv import DATA, fold_of_model, internal_test_ids  # noqa: E402
from loop_score_experiment import auc, fit_logistic, predict  # noqa: E402

from meshseg import _native  # noqa: E402
from meshseg.evaluation import read_categories  # noqa: E402
from meshseg.learning import princeton_models, read_labels, training_set  # noqa: E402
from meshseg.mesh import load_mesh  # noqa: E402
from meshseg.model import load_model  # noqa: E402

NEAR_HOPS = 2
FEATURE_NAMES = ["mean_h", "min_h", "max_h", "dihedral", "log_len_sqrt_small", "log_small_frac",
                 "log_large_frac", "small_neighbours", "len_share_small", "large_neighbours"]
# The features of the shipped score (the default of --features). Five more were tried at
# e96987c (RESULTS.md) and dropped.
SHIPPED_FEATURES = list(range(10))


def edge_tables(V, F):
    """Own edge numbering: unique sorted vertex pairs, each edge's faces (-1 if border)."""
    nv = len(V)
    a = np.concatenate([F[:, 0], F[:, 1], F[:, 2]])
    b = np.concatenate([F[:, 1], F[:, 2], F[:, 0]])
    face = np.tile(np.arange(len(F)), 3)
    key = np.minimum(a, b).astype(np.int64) * nv + np.maximum(a, b)
    keys, inverse = np.unique(key, return_inverse=True)
    edges = np.c_[keys // nv, keys % nv]
    faces = np.full((len(keys), 2), -1)
    order = np.argsort(inverse, kind="stable")
    inv_sorted = inverse[order]
    first = np.r_[True, inv_sorted[1:] != inv_sorted[:-1]]
    faces[inv_sorted[first], 0] = face[order][first]
    second = ~first
    faces[inv_sorted[second], 1] = face[order][second]
    length = np.linalg.norm(V[edges[:, 0]] - V[edges[:, 1]], axis=1)
    return edges, faces, length


def near_vertices(edges, nv, seeds, hops):
    mask = np.zeros(nv, bool)
    mask[seeds] = True
    for _ in range(hops):
        grown = mask.copy()
        grown[edges[mask[edges[:, 0]], 1]] = True
        grown[edges[mask[edges[:, 1]], 0]] = True
        mask = grown
    return mask


def human_agreement(V, F, labels, pairs, truths):
    """Per boundary (pairs of `labels`), the mean over humans of the length fraction of its edges
    with both ends within NEAR_HOPS rings of a human cut."""
    edges, faces, length = edge_tables(V, F)
    inner = faces[:, 1] >= 0
    e, f0, f1 = np.flatnonzero(inner), faces[inner, 0], faces[inner, 1]
    la, lb = labels[f0], labels[f1]
    cut = la != lb
    e, la, lb = e[cut], la[cut], lb[cut]
    lo, hi = np.minimum(la, lb), np.maximum(la, lb)
    index = {(int(x), int(y)): i for i, (x, y) in enumerate(pairs)}
    which = np.array([index[(int(x), int(y))] for x, y in zip(lo, hi)], int)
    total = np.bincount(which, weights=length[e], minlength=len(pairs))
    y = np.zeros(len(pairs))
    for t in truths:
        t = np.asarray(t)
        hcut = faces[inner][t[faces[inner, 0]] != t[faces[inner, 1]]] if False else None
        ie = np.flatnonzero(inner)
        hc = ie[t[faces[ie, 0]] != t[faces[ie, 1]]]
        seeds = np.unique(edges[hc].ravel())
        near = near_vertices(edges, len(V), seeds, NEAR_HOPS)
        ok = near[edges[e, 0]] & near[edges[e, 1]]
        y += np.bincount(which, weights=length[e] * ok, minlength=len(pairs)) / np.maximum(total, 1e-300)
    return y / max(len(truths), 1)


def merge_gains(V, F, labels, pairs, truths):
    """Per boundary, 1 - RI after merging its two segments alone minus 1 - RI before (> 0: the
    merge hurts)."""
    before = dict(_native.evaluate_segmentation(V, F, labels, truths))["rand_index_error"]
    out = np.zeros(len(pairs))
    for i, (a, b) in enumerate(pairs):
        merged = np.where(labels == b, a, labels)
        out[i] = dict(_native.evaluate_segmentation(V, F, merged, truths))["rand_index_error"] - before
    return out


def target(r, label):
    """The label a fit learns: the humans' agreement (soft), or "merging alone hurts" (1 - RI
    rises by more than 0.01 points), or their mean."""
    if label == "near":
        return r["y"]
    hurts = (r["d_ri"] > 1e-4).astype(float)
    return hurts if label == "ri" else 0.5 * (hurts + r["y"])


def prepare(args):
    """Per (seed, model): V, F, H, segment()'s labels, boundaries, features, labels. Cached."""
    if os.path.exists(args.work):
        with open(args.work, "rb") as f:
            return pickle.load(f)
    models = princeton_models(DATA)
    categories = read_categories(DATA)
    untouched_ids = internal_test_ids()
    X, p, ranges, _ = training_set(models, args.cache, progress=False)
    data = {"chosen": {}, "untouched": {}}
    meshes = {}
    t0 = time.process_time()
    for m, (a, b) in zip(models, ranges):
        mesh = load_mesh(m.mesh_path)
        truths = [np.asarray(read_labels(s, mesh.num_faces)) for s in m.seg_paths]
        meshes[m.model_id] = (mesh.V, mesh.F, truths, categories.get(m.model_id, "?"))
    boundary_models = {}

    def model_file(name):
        if name not in boundary_models:
            boundary_models[name] = load_model(os.path.join(args.model_dir, name))
        return boundary_models[name]

    def one(m, a, b, name):
        V, F, truths, category = meshes[m.model_id]
        H = model_file(name).evaluate(np.ascontiguousarray(X[a:b]))
        seg = _native.segment(V, F, H, {"merge_weak_boundaries": False}, [])
        labels = np.asarray(seg["face_labels"])
        bd = _native.segmentation_boundaries(V, F, H, labels)
        pairs = np.asarray(bd["pairs"])
        y = human_agreement(V, F, labels, pairs, truths)
        return dict(id=m.model_id, category=category, H=H, labels=labels, pairs=pairs,
                    x=np.asarray(bd["features"]), y=y, d_ri=merge_gains(V, F, labels, pairs, truths),
                    human_segments=[len(np.unique(t)) for t in truths])

    for seed in args.seeds:
        position = fold_of_model(DATA, seed, untouched_ids)
        tag = f"_seed{seed}" if seed else ""
        for m, (a, b) in zip(models, ranges):
            if m.model_id in untouched_ids:
                continue
            k = position[m.model_id]
            r = one(m, a, b, f"fold{k}_T50{tag}_internal.json")
            r["fold"] = k
            data["chosen"][(seed, m.model_id)] = r
        print(f"seed {seed} prepared ({time.process_time() - t0:.0f} s CPU)", flush=True)
    for m, (a, b) in zip(models, ranges):
        if m.model_id in untouched_ids:
            data["untouched"][m.model_id] = one(m, a, b, "internal95_T50.json")
    data["meshes"] = {i: (V, F, truths) for i, (V, F, truths, _) in meshes.items()}
    with open(args.work, "wb") as f:
        pickle.dump(data, f)
    print(f"prepared: {time.process_time() - t0:.0f} s CPU", flush=True)
    return data


def score_dict(fit):
    mu, sd, w = fit
    return {"mean": list(mu), "scale": list(sd), "weight": list(w[:-1]), "bias": float(w[-1])}


def select(fit, cols):
    """A fit on the columns `cols` as a 10-feature score (other columns weight 0, scale 1)."""
    mu, sd, w = fit
    n = len(FEATURE_NAMES)
    M, S, W = np.zeros(n), np.ones(n), np.zeros(n + 1)
    M[cols], S[cols], W[cols], W[-1] = mu, sd, w[:-1], w[-1]
    return M, S, W


def evaluate(r, meshes, merges, t):
    V, F, truths = meshes[r["id"]]
    parent = np.arange(r["labels"].max() + 1)
    for a, b, p in merges:
        if p >= t:
            break
        parent[parent == b] = a
    labels = parent[r["labels"]]
    score = dict(_native.evaluate_segmentation(V, F, labels, truths))
    return score["rand_index_error"], len(np.unique(labels))


def outside(rows):
    by = {}
    for r in rows:
        by.setdefault(r[1], []).append(r)
    ratios = {c: np.mean([x[3] for x in v]) / np.mean([np.mean(x[4]) for x in v]) for c, v in by.items()}
    return sorted(c for c, q in ratios.items() if not 1 / 1.3 <= q <= 1.3), by


def run(args, data, cols, label, thresholds):
    """The table of one feature set and label: chosen-on (fits on the other 4 folds) and
    untouched (a fit on all 95 of the seeds pooled) per threshold; returns the pooled fit."""
    meshes = data["meshes"]
    chosen, untouched = data["chosen"], data["untouched"]
    t0 = time.process_time()
    rows = {t: {s: [] for s in args.seeds} for t in thresholds}
    aucs = []
    for seed in args.seeds:
        mine = [r for (s, _), r in chosen.items() if s == seed]
        for k in sorted({r["fold"] for r in mine}):
            train = [r for r in mine if r["fold"] != k]
            Xtr = np.concatenate([r["x"][:, cols] for r in train])
            ytr = np.concatenate([target(r, label) for r in train])
            fit = fit_logistic(Xtr, ytr, l2=args.l2)
            test = [r for r in mine if r["fold"] == k]
            q = predict(fit, np.concatenate([r["x"][:, cols] for r in test]))
            aucs.append(auc(q, np.concatenate([r["y"] for r in test]) >= 0.5))
            sd = score_dict(select(fit, cols))
            for r in test:
                V, F, _ = meshes[r["id"]]
                merges = _native.segmentation_boundary_merges(V, F, r["H"], r["labels"], 1.01, sd)
                for t in thresholds:
                    e, n = evaluate(r, meshes, merges, t)
                    rows[t][seed].append((r["id"], r["category"], e, n, r["human_segments"]))
    pooled = [r for (s, _), r in chosen.items() if s in args.seeds]
    fit = fit_logistic(np.concatenate([r["x"][:, cols] for r in pooled]),
                       np.concatenate([target(r, label) for r in pooled]), l2=args.l2)
    full = select(fit, cols)
    sd = score_dict(full)
    urows = {t: [] for t in thresholds}
    for r in untouched.values():
        V, F, _ = meshes[r["id"]]
        merges = _native.segmentation_boundary_merges(V, F, r["H"], r["labels"], 1.01, sd)
        for t in thresholds:
            e, n = evaluate(r, meshes, merges, t)
            urows[t].append((r["id"], r["category"], e, n, r["human_segments"]))
    print(f"features {[FEATURE_NAMES[c] for c in cols]}, label {label}, l2 {args.l2}; CV AUC "
          f"(near >= 0.5) {np.mean(aucs):.3f}; {time.process_time() - t0:.0f} s CPU")
    print("| t | chosen-on per seed | chosen-on mean | untouched | segments chosen-on / untouched "
          "(humans 8.1 / 8.0) | outside 1.3x chosen-on / untouched |")
    print("|---|---|---|---|---|---|")
    for t in thresholds:
        per = [100 * np.mean([x[2] for x in rows[t][s]]) for s in args.seeds]
        allc = [x for s in args.seeds for x in rows[t][s]]
        oc, byc = outside(allc)
        ou, byu = outside(urows[t])
        print(f"| {t:g} | {' / '.join(f'{v:.2f}' for v in per)} | {np.mean(per):.2f} % | "
              f"{100 * np.mean([x[2] for x in urows[t]]):.2f} % | "
              f"{np.mean([x[3] for x in allc]):.1f} / {np.mean([x[3] for x in urows[t]]):.1f} | "
              f"{len(oc)} / {len(ou)} |")
        if args.per_category:
            for name, by in (("chosen-on", byc), ("untouched", byu)):
                print(f"    {name}: " + "  ".join(
                    f"{c} {np.mean([x[3] for x in v]):.1f}/{np.mean([np.mean(x[4]) for x in v]):.1f}"
                    f" ({100 * np.mean([x[2] for x in v]):.1f})" for c, v in sorted(by.items())))
        if args.per_model:
            with open(f"{args.per_model}_{label}_{'-'.join(map(str, cols))}_t{t:g}.tsv", "w") as f:
                for seed in args.seeds:
                    for x in rows[t][seed]:
                        f.write(f"{seed}\t{x[0]}\t{x[1]}\t{x[2]:.6f}\t{x[3]}\n")
                for x in urows[t]:
                    f.write(f"u\t{x[0]}\t{x[1]}\t{x[2]:.6f}\t{x[3]}\n")
    M, S, W = full
    print("pooled fit (all 95, seeds " + ",".join(map(str, args.seeds)) + "):")
    print("  mean   = {" + ", ".join(f"{v:.8g}" for v in M) + "}")
    print("  scale  = {" + ", ".join(f"{v:.8g}" for v in S) + "}")
    print("  weight = {" + ", ".join(f"{v:.8g}" for v in W[:-1]) + "}")
    print(f"  bias   = {W[-1]:.8g}", flush=True)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--model-dir", default="/tmp/gen-models")
    parser.add_argument("--cache", default="/tmp/gen-cache")
    parser.add_argument("--work", default="/tmp/segcount/merge.pkl")
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--thresholds", default="0,0.1,0.2,0.3,0.4,0.5,0.6")
    parser.add_argument("--features", default=",".join(map(str, SHIPPED_FEATURES)),
                        help="columns of FEATURE_NAMES (numbers or names); several sets "
                        "separated by /")
    parser.add_argument("--l2", type=float, default=1e-2)
    parser.add_argument("--label", default="both",
                        help="near, ri or both (several separated by ,)")
    parser.add_argument("--per-category", action="store_true")
    parser.add_argument("--per-model", help="prefix of per-model TSV files (one per row)")
    args = parser.parse_args()
    args.seeds = [int(s) for s in args.seeds.split(",")]
    thresholds = [float(t) for t in args.thresholds.split(",")]
    data = prepare(args)
    for label in args.label.split(","):
        assert label in ("near", "ri", "both"), label
        for group in args.features.split("/"):
            cols = [int(c) if c.isdigit() else FEATURE_NAMES.index(c) for c in group.split(",")]
            run(args, data, cols, label, thresholds)
    return 0


if __name__ == "__main__":
    sys.exit(main())
