#!/usr/bin/python3
"""Whether a learned score can decide which added loops to keep: features, labels and CV figures.

segment() keeps the level of most boundary evidence and adds the loops of the other levels whose
mean H is at least 0.1 (level_selection.cpp, kAddedLoopMinMeanH). This script rebuilds that
step in Python from the stage bindings (segmentation_level_loops, segmentation_label_loops),
checks that it reproduces segment() (with score_added_loops off), and for every candidate loop (a closed loop of a level
other than the kept one) computes features and a label:

  label = 1 when >= 70 % of the loop's vertices lie within 2 edges of a human boundary vertex,
          in the majority of the model's human segmentations.

Features: mean, min and max H (length-weighted mean), log(length / sqrt(area)), the level's
offset from the kept level, the smaller side's area fraction (cutting the mesh along the loop
alone), the mean dihedral angle along the loop (signed: > 0 concave), and the distance from
the loop to the nearest kept-level loop / sqrt(area).

A logistic regression (numpy, standardised features, L2) is cross-validated over the same 5
folds as run_learning_cv.py --internal-test (seed 0; H of each held-out model from the fold
model that did not see it): the script prints the AUC of mean H alone and of the classifier,
then re-runs the pipeline with "keep the candidate when p >= t" for a few t and prints the mean
1 - RI and segment counts (chosen-on figure), and with the model trained on all 95 candidates
(and H from internal95_T50.json) the same on the 19 internal test models (untouched).

Needs the fold models of run_learning_cv.py in --model-dir (fold{k}_T50_internal.json,
internal95_T50.json) and its feature cache.

Usage: bench/loop_score_experiment.py --model-dir /tmp/gen-models --cache /tmp/gen-cache
    [--candidates /tmp/gen-loopcand.pkl] [--thresholds 0.3,0.4,0.5,0.6]
"""

import argparse
import os
import pickle
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_learning_cv import DATA, fold_of_model, internal_test_ids  # noqa: E402

from meshseg import _native  # noqa: E402
from meshseg.evaluation import read_categories  # noqa: E402
from meshseg.learning import princeton_models, read_labels, training_set  # noqa: E402
from meshseg.mesh import load_mesh  # noqa: E402
from meshseg.model import load_model  # noqa: E402

FEATURES = ["mean_h", "min_h", "max_h", "log_length", "level_offset", "small_side",
            "dihedral", "kept_distance"]
NEAR_HOPS = 2
NEAR_FRACTION = 0.7
BASE_MIN_MEAN_H = 0.1  # kAddedLoopMinMeanH


class MeshInfo:
    """Edges, lengths, areas, vertex adjacency and per-edge signed dihedral angle of a mesh."""

    def __init__(self, V, F):
        self.V, self.F = V, F
        self.edges = _native.mesh_edges(V, F)
        self.edge_index = {(int(a), int(b)): i for i, (a, b) in enumerate(self.edges)}
        self.length = np.linalg.norm(V[self.edges[:, 0]] - V[self.edges[:, 1]], axis=1)
        cross = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
        self.face_area = 0.5 * np.linalg.norm(cross, axis=1)
        self.area = self.face_area.sum()
        normal = cross / np.maximum(2 * self.face_area[:, None], 1e-300)
        # signed dihedral per edge: angle between the two face normals, > 0 where concave
        faces_of = {}
        for f, tri in enumerate(F):
            for k in range(3):
                a, b = int(tri[k]), int(tri[(k + 1) % 3])
                faces_of.setdefault((min(a, b), max(a, b)), []).append((f, int(tri[(k + 2) % 3])))
        self.dihedral = np.zeros(len(self.edges))
        for (a, b), fs in faces_of.items():
            if len(fs) != 2:
                continue
            (f1, _), (f2, opp2) = fs
            angle = np.arccos(np.clip(normal[f1] @ normal[f2], -1, 1))
            concave = (V[opp2] - V[a]) @ normal[f1] > 0
            self.dihedral[self.edge_index[(a, b)]] = angle if concave else -angle

    def loop_edges(self, loop):
        return np.array([self.edge_index[(min(a, b), max(a, b))]
                         for a, b in zip(loop, np.roll(loop, -1))])

    def near(self, vertices, hops):
        """Boolean per vertex: within `hops` edges of `vertices`."""
        mask = np.zeros(len(self.V), bool)
        mask[vertices] = True
        a, b = self.edges[:, 0], self.edges[:, 1]
        for _ in range(hops):
            grown = mask.copy()
            grown[b[mask[a]]] = True
            grown[a[mask[b]]] = True
            mask = grown
        return mask


def mean_h(info, H, loop):
    e = info.loop_edges(loop)
    return float((H[e] * info.length[e]).sum() / info.length[e].sum())


def model_candidates(model, H, categories, quick=False):
    """Rebuild segment()'s level selection; candidate loops of the other levels with features
    and labels; everything needed to re-run the last step. `quick`: no small-side feature and
    no near-human-cut label (NaN and -1: both cost a labelling per candidate)."""
    mesh = load_mesh(model.mesh_path)
    V, F = mesh.V, mesh.F
    info = MeshInfo(V, F)
    thresholds = _native.segmentation_level_thresholds({})
    levels = []
    for t in thresholds:
        closed = [np.asarray(l) for l in _native.segmentation_level_loops(V, F, H, t, {})]
        order = sorted(range(len(closed)), key=lambda i: -mean_h(info, H, closed[i]))
        out = _native.segmentation_label_loops(V, F, H, [closed[i] for i in order], {})
        levels.append((closed, out))
    best = 0
    for k in range(1, len(levels)):
        if levels[k][1]["boundary_evidence"] > levels[best][1]["boundary_evidence"]:
            best = k
    kept = [np.asarray(l) for l in levels[best][1]["boundary_loops"]]
    kept_vertices = np.unique(np.concatenate(kept)) if kept else np.zeros(0, int)
    truths = [read_labels(s, mesh.num_faces) for s in model.seg_paths]
    human_near = []
    for labels in ([] if quick else truths):
        # vertices of edges between faces of different labels
        fv = F
        boundary = set()
        e_faces = {}
        for f, tri in enumerate(fv):
            for k in range(3):
                a, b = int(tri[k]), int(tri[(k + 1) % 3])
                e_faces.setdefault((min(a, b), max(a, b)), []).append(labels[f])
        for (a, b), ls in e_faces.items():
            if len(set(ls)) > 1:
                boundary.update((a, b))
        human_near.append(info.near(np.array(sorted(boundary), dtype=int), NEAR_HOPS))
    cands = []
    kept_points = V[kept_vertices]
    for k, (closed, _) in enumerate(levels):
        if k == best:
            continue
        for loop in closed:
            e = info.loop_edges(loop)
            h = H[e]
            if quick:
                side = np.array([np.nan, np.nan])
            else:
                cut = _native.segmentation_label_loops(V, F, H, [loop], {"thesis_pipeline": True})
                fl = np.asarray(cut["face_labels"])
                side = np.bincount(fl, weights=info.face_area, minlength=2) / info.area
            dist = (np.sqrt(((V[loop][:, None, :] - kept_points[None]) ** 2).sum(-1).min())
                    / np.sqrt(info.area)) if len(kept_points) else 1.0
            votes = [hn[loop].mean() >= NEAR_FRACTION for hn in human_near]
            cands.append(dict(
                loop=loop, level=k,
                x=[mean_h(info, H, loop), h.min(), h.max(),
                   np.log(info.length[e].sum() / np.sqrt(info.area)), thresholds[k] - thresholds[best],
                   side.min() if len(side) > 1 else 0.0,
                   float((info.dihedral[e] * info.length[e]).sum() / info.length[e].sum()), dist],
                label=int(sum(votes) * 2 > len(votes)) if votes else -1))
    return dict(id=model.model_id, category=categories.get(model.model_id, "?"), V=V, F=F, H=H,
                kept=kept, cands=cands, truths=truths,
                human_segments=[len(np.unique(t)) for t in truths])


def run_selected(m, keep, loops_out=None):
    """The pipeline's last step with the candidates `keep` (bool per candidate) added; returns
    (1 - RI, segments); the loops kept go to loops_out (a list) if given."""
    info_h = [c["x"][0] for c in m["cands"]]
    chosen = sorted((i for i, k in enumerate(keep) if k), key=lambda i: -info_h[i])
    loops = m["kept"] + [m["cands"][i]["loop"] for i in chosen]
    out = _native.segmentation_label_loops(m["V"], m["F"], m["H"], loops, {})
    score = dict(_native.evaluate_segmentation(m["V"], m["F"], out["face_labels"], m["truths"]))
    if loops_out is not None:
        loops_out.extend(np.asarray(l) for l in out["boundary_loops"])
    return score["rand_index_error"], out["num_segments"]


def leave_one_out(data, path, reuse=None):
    """Per model, the candidates the mean-H rule adds that survive into the final loops, and the
    1 - RI change when each one alone is left out (> 0: the loop helps). Cached in `path`.
    `reuse`: model id -> rows already computed for it (the same candidates)."""
    if os.path.exists(path):
        with open(path, "rb") as f:
            return pickle.load(f)
    out = []
    for m in data:
        if reuse and m["id"] in reuse:
            out.append(reuse[m["id"]])
            continue
        keep = np.array([c["x"][0] >= BASE_MIN_MEAN_H for c in m["cands"]], bool)
        final = []
        e0, s0 = run_selected(m, keep, final)
        rows = []
        for i in np.flatnonzero(keep):
            loop = m["cands"][i]["loop"]
            if not any(len(f) == len(loop) and np.array_equal(f, loop) for f in final):
                continue
            without = keep.copy()
            without[i] = False
            e, s = run_selected(m, without)
            rows.append((int(i), e - e0, s0 - s))
        out.append(rows)
    with open(path, "wb") as f:
        pickle.dump(out, f)
    return out


def loo_experiment(cv, test, fold, path, thresholds, label="helps", columns=None, penalty=0.0,
                   reuse=None):
    """Learn which surviving added loops help the Rand index (label "helps": leaving the loop out
    raises 1 - RI by more than 0.01 points; drop those scored below t) or hurt it (label "hurts":
    leaving it out lowers 1 - RI by more than 0.01 points; drop those scored t or above) or cost
    too much for the segments they add (label "cost": its 1 - RI gain is below `penalty` points
    per segment it adds, plus 0.01 points; drop those scored t or above), CV over the folds."""
    columns = list(range(len(FEATURES))) if columns is None else columns
    names = [FEATURES[j] for j in columns]
    loo = leave_one_out(cv + test, path, reuse)
    loo_cv, loo_test = loo[:len(cv)], loo[len(cv):]

    def stack(ms, ls):
        X = np.array([m["cands"][i]["x"] for m, rows in zip(ms, ls) for i, _, _ in rows], float)
        d = np.array([d for rows in ls for _, d, _ in rows], float)
        return X, d

    X, d = stack(cv, loo_cv)
    added = np.array([a for rows in loo_cv for _, _, a in rows], float)
    if label == "helps":
        y = (d > 1e-4).astype(float)
    elif label == "hurts":
        y = (d < -1e-4).astype(float)
    else:
        y = (d < 1e-4 + penalty / 100 * added).astype(float)
        print(f"label cost: {int(y.sum())} of {len(y)} surviving added loops gain less than "
              f"{penalty} points per segment they add (+0.01)")
    n_added = sum(len(r) for r in loo_cv)
    print(f"\nleave-one-out: {n_added} added loops survive on the 95 ({n_added / len(cv):.1f} per "
          f"model); {int((d > 1e-4).sum())} help (1 - RI up by > 0.01 points without them), "
          f"{int((d < -1e-4).sum())} hurt, mean change {100 * d.mean():+.3f} points per loop")
    X = X[:, columns]
    print(f"single-feature AUC ({label}): " + "  ".join(
        f"{n} {auc(X[:, j], y):.3f}" for j, n in enumerate(names)))
    cand_fold = np.concatenate([np.full(len(r), f) for r, f in zip(loo_cv, fold)])
    prob = np.zeros(len(X))
    for k in sorted(set(fold)):
        fit = fit_logistic(X[cand_fold != k], y[cand_fold != k])
        prob[cand_fold == k] = predict(fit, X[cand_fold == k])
    print(f"CV AUC ({label}): logistic regression {auc(prob, y):.3f}")
    fit_all = fit_logistic(X, y)
    print("coefficients (standardised, on all 95): " + "  ".join(
        f"{n} {w:+.6g}" for n, w in zip(names + ["bias"], fit_all[2])))
    print("  raw features: mean " + " ".join(f"{v:.6g}" for v in fit_all[0]) + "; scale " +
          " ".join(f"{v:.6g}" for v in fit_all[1]))
    Xt, _ = stack(test, loo_test)
    Xt = Xt[:, columns] if len(Xt) else Xt
    prob_t = predict(fit_all, Xt) if len(Xt) else np.zeros(0)

    def rows_for(ms, ls, probs, t):
        rows, j = [], 0
        for m, lr in zip(ms, ls):
            keep = np.array([c["x"][0] >= BASE_MIN_MEAN_H for c in m["cands"]], bool)
            for i, _, _ in lr:
                if (probs[j] < t) if label == "helps" else (probs[j] >= t):
                    keep[i] = False
                j += 1
            e, s = run_selected(m, keep)
            rows.append((e, s, m["category"], m["human_segments"]))
        return rows

    never = -1.0 if label == "helps" else 1.1  # a threshold that drops nothing
    base_rows = rows_for(cv, loo_cv, prob, never)
    base = np.array([r[0] for r in base_rows])
    summary("chosen-on, mean-H rule (reproduces segment())", base_rows)
    summary("untouched, mean-H rule", rows_for(test, loo_test, prob_t, never))
    for t in thresholds:
        rule = f"p(helps) < {t}" if label == "helps" else f"p({label}) >= {t}"
        rows = rows_for(cv, loo_cv, prob, t)
        if label == "cost":
            rule += f" (penalty {penalty})"
        rule += " [" + ",".join(names) + "]"
        summary(f"chosen-on, drop surviving added loops with {rule}", rows)
        diff = 100 * (np.array([r[0] for r in rows]) - base)
        print(f"    paired against the mean-H rule: {diff.mean():+.3f} points (standard error "
              f"{diff.std(ddof=1) / np.sqrt(len(diff)):.3f}); {int((diff < -1e-3).sum())} models better, "
              f"{int((diff > 1e-3).sum())} worse")
        summary(f"untouched, drop surviving added loops with {rule}",
                rows_for(test, loo_test, prob_t, t))


def fit_logistic(X, y, l2=1e-2, iterations=500):
    """Standardised L2 logistic regression by Newton's method: (mean, scale, weights, bias)."""
    mu, sd = X.mean(0), X.std(0) + 1e-12
    Z = np.c_[(X - mu) / sd, np.ones(len(X))]
    w = np.zeros(Z.shape[1])
    for _ in range(iterations):
        q = 1 / (1 + np.exp(-Z @ w))
        g = Z.T @ (q - y) + l2 * np.r_[w[:-1], 0]
        Hs = (Z * (q * (1 - q))[:, None]).T @ Z + l2 * np.diag(np.r_[np.ones(len(w) - 1), 0])
        step = np.linalg.solve(Hs, g)
        w -= step
        if np.abs(step).max() < 1e-8:
            break
    return mu, sd, w


def predict(fit, X):
    mu, sd, w = fit
    return 1 / (1 + np.exp(-(np.c_[(X - mu) / sd, np.ones(len(X))] @ w)))


def auc(score, y):
    order = np.argsort(score)
    ranks = np.empty(len(score))
    ranks[order] = np.arange(1, len(score) + 1)
    pos = y == 1
    return (ranks[pos].sum() - pos.sum() * (pos.sum() + 1) / 2) / max(pos.sum() * (~pos).sum(), 1)


SUMMARY = dict(out=None, seed=0, tag="")


def summary(name, rows):
    """Print the mean 1 - RI and segment counts of pipeline rows (and append them, with the
    per-category counts, to SUMMARY["out"] as a JSON line when set)."""
    e = 100 * np.mean([r[0] for r in rows])
    ours = np.mean([r[1] for r in rows])
    humans = np.mean([np.mean(r[3]) for r in rows])
    by = {}
    for r in rows:
        by.setdefault(r[2], []).append(r)
    outside = sum(1 for v in by.values()
                  if not 1 / 1.3 <= np.mean([r[1] for r in v]) / np.mean([np.mean(r[3]) for r in v]) <= 1.3)
    print(f"  {name}: 1 - RI {e:.2f}%  segments {ours:.1f} (humans {humans:.1f})  "
          f"categories outside 1.3x: {outside} of {len(by)}")
    if SUMMARY["out"]:
        import json
        with open(SUMMARY["out"], "a") as f:
            f.write(json.dumps(dict(
                seed=SUMMARY["seed"], tag=SUMMARY["tag"], name=name, error=e, segments=ours,
                humans=humans, errors={c: 100 * float(np.mean([r[0] for r in v])) for c, v in by.items()},
                ours={c: float(np.mean([r[1] for r in v])) for c, v in by.items()},
                theirs={c: float(np.mean([np.mean(r[3]) for r in v])) for c, v in by.items()},
                per_model=[float(r[0]) for r in rows])) + "\n")
    return e


def aggregate(path):
    """Mean over partition seeds of the rows of a --summary-out file, per (tag, row name)."""
    import json
    rows = [json.loads(l) for l in open(path) if l.strip()]
    groups = {}
    for r in rows:
        groups.setdefault((r["tag"], r["name"]), {})[r["seed"]] = r
    for (tag, name), by_seed in groups.items():
        seeds = sorted(by_seed)
        rs = [by_seed[s] for s in seeds]
        cats = sorted(rs[0]["ours"])
        ours = {c: np.mean([r["ours"][c] for r in rs]) for c in cats}
        theirs = {c: np.mean([r["theirs"][c] for r in rs]) for c in cats}
        outside = sum(1 for c in cats if not 1 / 1.3 <= ours[c] / theirs[c] <= 1.3)
        print(f"{tag} | {name} | seeds {','.join(map(str, seeds))}: 1 - RI "
              f"{np.mean([r['error'] for r in rs]):.2f}% (" +
              " / ".join(f"{r['error']:.2f}" for r in rs) + f"), segments "
              f"{np.mean([r['segments'] for r in rs]):.1f} (humans {rs[0]['humans']:.1f}), "
              f"outside 1.3x {outside} of {len(cats)}")
        print("    ours/humans: " + "  ".join(f"{c} {ours[c]:.1f}/{theirs[c]:.1f}" for c in cats))


def speed(cache):
    """segment() CPU and wall time per shared model with the score on and off (H from the
    shipped model on cached features): medians over the 114 models."""
    from meshseg.learning import princeton_models as models_of
    models = models_of(DATA)
    X, _, ranges, _ = training_set(models, cache)
    shipped = load_model(None)
    rows = []
    for model, (a, b) in zip(models, ranges):
        mesh = load_mesh(model.mesh_path)
        H = shipped.evaluate(np.ascontiguousarray(X[a:b]))
        row = []
        for options in ({"score_added_loops": False}, {}):
            cpu, wall = time.process_time(), time.perf_counter()
            out = _native.segment(mesh.V, mesh.F, H, options, [])
            row += [time.process_time() - cpu, time.perf_counter() - wall, out["num_segments"]]
        rows.append(row)
    R = np.array(rows)
    print(f"segment() over {len(R)} models: median CPU off / on {np.median(R[:, 0]):.3f} / "
          f"{np.median(R[:, 3]):.3f} s, wall {np.median(R[:, 1]):.3f} / {np.median(R[:, 4]):.3f} s; "
          f"median extra CPU {np.median(R[:, 3] - R[:, 0]):+.4f} s; segments {R[:, 2].mean():.1f} / "
          f"{R[:, 5].mean():.1f} (shipped model, its own training set)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model-dir", default="/tmp/gen-models")
    ap.add_argument("--cache", default="/tmp/gen-cache")
    ap.add_argument("--candidates", default=None,
                    help="candidate cache (default /tmp/gen-loopcand.pkl, seed S: "
                         "/tmp/gen-loopcand-seedS.pkl)")
    ap.add_argument("--partition-seed", type=int, default=0,
                    help="the folds of run_learning_cv.py --internal-test --partition-seed S (its "
                         "fold models fold{k}_T50_seedS_internal.json must be in --model-dir)")
    ap.add_argument("--untouched-from", default=None,
                    help="candidate cache of another seed to take the 19 untouched models from "
                         "(their H comes from internal95_T50.json whatever the seed)")
    ap.add_argument("--untouched-loo-from", default=None,
                    help="leave-one-out cache of the run --untouched-from comes from")
    ap.add_argument("--segment-penalty", type=float, default=0.0,
                    help="with --loo-label cost: points of 1 - RI a loop must gain per segment it adds")
    ap.add_argument("--quick", action="store_true",
                    help="candidates without the small-side feature and the near-human-cut label "
                         "(enough for --loo with the 5 features mean_h,min_h,max_h,log_length,dihedral)")
    ap.add_argument("--summary-out", default=None,
                    help="append every pipeline row as a JSON line here (seed, figures, categories)")
    ap.add_argument("--aggregate", default=None,
                    help="only print the mean over seeds of a --summary-out file's rows")
    ap.add_argument("--speed", action="store_true",
                    help="only time segment() with the score on and off on the 114 shared models")
    ap.add_argument("--tag", default="", help="label of this run's rows in --summary-out")
    ap.add_argument("--thresholds", default="0.3,0.4,0.5,0.6")
    ap.add_argument("--loo", default=None,
                    help="also run the leave-one-out experiment; its labels are cached here")
    ap.add_argument("--loo-label", choices=("helps", "hurts", "cost"), default="helps",
                    help="with --loo: learn the loops that help (drop p < t) or hurt (drop p >= t)")
    ap.add_argument("--loo-features", default=",".join(FEATURES),
                    help="with --loo: the features the classifier uses (comma list)")
    ap.add_argument("--skip-near", action="store_true",
                    help="skip the near-human-cut classifier (with --loo)")
    args = ap.parse_args()
    if args.speed:
        speed(args.cache)
        return 0
    if args.aggregate:
        aggregate(args.aggregate)
        return 0
    SUMMARY.update(out=args.summary_out, seed=args.partition_seed, tag=args.tag)
    seed_tag = f"_seed{args.partition_seed}" if args.partition_seed else ""
    if args.candidates is None:
        args.candidates = f"/tmp/gen-loopcand{seed_tag.replace('_', '-')}.pkl"
    categories = read_categories(DATA)
    untouched = internal_test_ids()
    position = fold_of_model(DATA, args.partition_seed, untouched)
    reuse_candidates = {}
    if args.untouched_from:
        with open(args.untouched_from, "rb") as f:
            reuse_candidates = {m["id"]: m for m in pickle.load(f) if m["id"] in untouched}
    if os.path.exists(args.candidates):
        with open(args.candidates, "rb") as f:
            data = pickle.load(f)
    else:
        models = princeton_models(DATA)
        X, p, ranges, _ = training_set(models, args.cache)
        fold_models = {k: load_model(os.path.join(args.model_dir,
                                                  f"fold{k}_T50{seed_tag}_internal.json"))
                       for k in sorted(set(position.values()))}
        full = load_model(os.path.join(args.model_dir, "internal95_T50.json"))
        data = []
        t = time.perf_counter()
        for model, (a, b) in zip(models, ranges):
            if model.model_id in reuse_candidates:
                data.append(reuse_candidates[model.model_id])
                continue
            bm = full if model.model_id in untouched else fold_models[position[model.model_id]]
            H = bm.evaluate(np.ascontiguousarray(X[a:b]))
            data.append(model_candidates(model, H, categories, args.quick))
            print(f"  model {model.model_id}: {len(data[-1]['cands'])} candidates "
                  f"({time.perf_counter() - t:.0f} s)", flush=True)
        with open(args.candidates, "wb") as f:
            pickle.dump(data, f)
    cv = [m for m in data if m["id"] not in untouched]
    test = [m for m in data if m["id"] in untouched]
    fold = np.array([position[m["id"]] for m in cv])

    def stack(ms):
        X = np.array([c["x"] for m in ms for c in m["cands"]], float)
        y = np.array([c["label"] for m in ms for c in m["cands"]], float)
        return X, y

    if args.loo:
        reuse = None
        if args.untouched_loo_from and args.untouched_from:
            with open(args.untouched_from, "rb") as f:
                other = pickle.load(f)
            with open(args.untouched_loo_from, "rb") as f:
                other_loo = pickle.load(f)
            order = [m for m in other if m["id"] not in untouched] + [m for m in other if m["id"] in untouched]
            reuse = {m["id"]: rows for m, rows in zip(order, other_loo) if m["id"] in untouched}
        loo_experiment(cv, test, fold, args.loo, [float(t) for t in args.thresholds.split(",")],
                       args.loo_label, [FEATURES.index(n) for n in args.loo_features.split(",")],
                       args.segment_penalty, reuse)
        if args.skip_near:
            return 0
    X, y = stack(cv)
    print(f"\n{len(X)} candidate loops on {len(cv)} chosen-on models, {int(y.sum())} near a human "
          f"cut ({100 * y.mean():.0f} %); {int((X[:, 0] >= BASE_MIN_MEAN_H).sum())} pass the mean-H rule, "
          f"of which {100 * y[X[:, 0] >= BASE_MIN_MEAN_H].mean():.0f} % near a human cut")
    print("single-feature AUC (chosen-on candidates): " + "  ".join(
        f"{n} {auc(X[:, j], y):.3f}" for j, n in enumerate(FEATURES)))
    # cross-validated probabilities
    cand_fold = np.concatenate([np.full(len(m["cands"]), f) for m, f in zip(cv, fold)])
    prob = np.zeros(len(X))
    for k in sorted(set(fold)):
        fit = fit_logistic(X[cand_fold != k], y[cand_fold != k])
        prob[cand_fold == k] = predict(fit, X[cand_fold == k])
    print(f"CV AUC: mean H alone {auc(X[:, 0], y):.3f}, logistic regression {auc(prob, y):.3f}")
    rule = X[:, 0] >= BASE_MIN_MEAN_H
    print(f"mean-H rule: precision {y[rule].mean():.3f}, recall {y[rule].sum() / y.sum():.3f}")
    thresholds = [float(t) for t in args.thresholds.split(",")]
    for t in thresholds:
        s = prob >= t
        print(f"p >= {t}: precision {y[s].mean() if s.any() else 0:.3f}, "
              f"recall {y[s].sum() / y.sum():.3f}, kept {int(s.sum())}")
    fit_all = fit_logistic(X, y)
    print("coefficients (standardised, on all 95): " + "  ".join(
        f"{n} {w:+.3f}" for n, w in zip(FEATURES + ["bias"], fit_all[2])))

    def pipeline_rows(ms, probs, t):
        rows, i = [], 0
        for m in ms:
            n = len(m["cands"])
            keep = probs[i:i + n] >= t if t is not None else np.array(
                [c["x"][0] >= BASE_MIN_MEAN_H for c in m["cands"]], bool)
            i += n
            e, s = run_selected(m, keep)
            rows.append((e, s, m["category"], m["human_segments"]))
        return rows

    Xt, yt = stack(test)
    prob_t = predict(fit_all, Xt) if len(Xt) else np.zeros(0)
    print(f"untouched candidates: {len(Xt)}, AUC mean H {auc(Xt[:, 0], yt):.3f}, "
          f"logistic {auc(prob_t, yt):.3f}")
    print("\npipeline (chosen-on: CV probabilities; untouched: model fitted on the 95)")
    summary("chosen-on, mean-H rule (reproduces segment())", pipeline_rows(cv, prob, None))
    summary("untouched, mean-H rule", pipeline_rows(test, prob_t, None))
    for t in thresholds:
        summary(f"chosen-on, p >= {t}", pipeline_rows(cv, prob, t))
        summary(f"untouched, p >= {t}", pipeline_rows(test, prob_t, t))
    return 0


if __name__ == "__main__":
    sys.exit(main())
