#!/usr/bin/python3
"""Quality by 6-fold cross-validation: edge precision/recall of H, segmentation 1 - Rand Index.

Cross-validation of the boundary-edge function on ../shared/data/princeton-seg: 6 folds, fold
k tests on the k-th model of every category and trains on the other five per category. For
several numbers of rounds T it prints the edge-level precision and recall of H > 0 against the
human boundaries (soft: p(e) is the fraction of humans cutting e), the balanced test error,
and, for the T values of --segment-rounds, the segmentation's mean 1 - Rand Index over the
test models. Times: features (cached after the first run) and boosting.

The pipeline turns small changes of H into different level choices, so the held-out mean moves
by a few tenths from one set of fold models to another. --every-model also segments every shared
model with every fold model and with the shipped default model, and prints those means: a
steadier figure than the held-out one (a fold model sees most of them in training, which does
not lower their error measurably here). --partition-seed S > 0 deals each category's six models
to the six folds in another order (a seeded shuffle), for repeated cross-validation: the mean
over several seeds estimates the error on unseen models better than one partition does.

Usage: bench/run_learning_cv.py [--rounds 10,25,50,100,200,300] [--segment-rounds 50,200]
    [--model-dir DIR] [--cache DIR] [--option NAME=VALUE] [--feature-option NAME=VALUE]
    [--per-model OUT.tsv] [--oracle-h] [--every-model] [--partition-seed S]
"""

import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))

from meshseg import _native  # noqa: E402
from meshseg.evaluation import read_categories  # noqa: E402
from meshseg.features import edge_feature_names, feature_option_defaults  # noqa: E402
from meshseg.learning import princeton_models, read_labels, training_set  # noqa: E402
from meshseg.model import BoundaryModel, load_model, save_model  # noqa: E402
from meshseg.segmentation import Segmenter  # noqa: E402

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "princeton-seg")


def fold_of_model(data_dir, seed=0):
    """Model id -> fold 1..6: its index in its category (categories.tsv), or with seed > 0 that
    index through a seeded permutation of 1..6 drawn per category."""
    import csv
    rows = []
    with open(os.path.join(data_dir, "categories.tsv")) as f:
        for row in csv.reader((l for l in f if not l.startswith("#")), delimiter="\t"):
            rows.append((int(row[0]), row[1], int(row[2])))
    rng = np.random.default_rng(seed)
    permutation = {}
    for category in sorted({c for _, c, _ in rows}):
        permutation[category] = rng.permutation(6) + 1 if seed > 0 else np.arange(1, 7)
    return {model_id: int(permutation[c][index - 1]) for model_id, c, index in rows}


def parse_options(pairs):
    """NAME=VALUE strings as a dict: integers where the value is one (the bindings refuse a
    float for an int option), floats otherwise."""
    return {k: int(v) if v.lstrip("-").isdigit() else float(v)
            for k, v in (o.split("=", 1) for o in pairs)}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", default="10,25,50,100,200,300")
    parser.add_argument("--segment-rounds", default="50,100,200")
    parser.add_argument("--folds", default="1,2,3,4,5,6")
    parser.add_argument("--cache", default=None)
    parser.add_argument("--option", action="append", default=[],
                        help="segmentation option NAME=VALUE (repeatable)")
    parser.add_argument("--feature-option", action="append", default=[],
                        help="feature option NAME=VALUE (repeatable; use a separate --model-dir)")
    parser.add_argument("--oracle-h", action="store_true",
                        help="segment with H = 2 p - 1 from the test model's own humans: what the "
                             "pipeline reaches with a perfect edge function (use --option threshold=-0.5)")
    parser.add_argument("--model-dir", default=None,
                        help="keep the fold models here and reuse them when present")
    parser.add_argument("--per-model", default=None,
                        help="write id, category, 1 - RI, segments and humans' segment counts here (TSV)")
    parser.add_argument("--every-model", action="store_true",
                        help="also segment every shared model with every fold model and with the "
                             "shipped default model, and print those means")
    parser.add_argument("--partition-seed", type=int, default=0,
                        help="deal the models to the folds in a seeded order (0: by index in "
                             "category); fold models are saved per seed")
    args = parser.parse_args()
    rounds = [int(r) for r in args.rounds.split(",")]
    segment_rounds = [int(r) for r in args.segment_rounds.split(",") if r]
    folds = [int(k) for k in args.folds.split(",")]
    T_max = max(rounds + segment_rounds)
    seg_options = parse_options(args.option)
    feature_options = parse_options(args.feature_option)
    if args.model_dir:
        os.makedirs(args.model_dir, exist_ok=True)

    models = princeton_models(DATA)
    position = fold_of_model(DATA, args.partition_seed)
    categories = read_categories(DATA)
    t = time.perf_counter()
    X, p, ranges, stats = training_set(models, args.cache, progress=True, **feature_options)
    print(f"features of {len(models)} models: {time.perf_counter() - t:.1f} s "
          f"({stats['meshes_from_cache']} from cache, {stats['feature_seconds_fresh']:.1f} s fresh)")
    row_model = np.concatenate([np.full(b - a, m.model_id) for m, (a, b) in zip(models, ranges)])

    edge_rows = {T: [] for T in rounds}
    seg_rows = {T: [] for T in segment_rounds}
    every_rows = {T: [] for T in segment_rounds}  # fold models on their training models
    for k in folds:
        test_ids = {m.model_id for m in models if position[m.model_id] == k}
        test = np.isin(row_model, list(test_ids))
        t = time.perf_counter()
        seed_tag = f"_seed{args.partition_seed}" if args.partition_seed else ""
        saved = (os.path.join(args.model_dir, f"fold{k}_T{T_max}{seed_tag}.json")
                 if args.model_dir else None)
        if saved and os.path.exists(saved):
            full = load_model(saved, feature_options)
        else:
            trained = _native.train_adaboost(np.ascontiguousarray(X[~test]), p[~test], {"rounds": T_max})
            full = BoundaryModel(trained["feature"], trained["threshold"], trained["polarity"],
                                 trained["alpha"], edge_feature_names(),
                                 {"feature_options": dict(feature_option_defaults(), **feature_options),
                                  "feature_version": int(_native.FEATURE_VERSION)})
            if saved:
                save_model(full, saved)
        boost = time.perf_counter() - t
        print(f"fold {k}: {full.rounds} rounds on {int((~test).sum())} edges in {boost:.1f} s")
        Xt, pt = np.ascontiguousarray(X[test]), p[test]
        for T in rounds:
            m = full.truncated(min(T, full.rounds))
            H = m.evaluate(Xt)
            chosen = H > 0
            precision = pt[chosen].sum() / max(chosen.sum(), 1)
            recall = pt[chosen].sum() / pt.sum()
            err = _native.weighted_training_error(m.feature, m.threshold, m.polarity, m.alpha,
                                                  33, Xt, pt, True)
            edge_rows[T].append((precision, recall, err))
        for T in segment_rounds:
            m = full.truncated(min(T, full.rounds))
            for model in models:
                if model.model_id not in test_ids and not args.every_model:
                    continue
                a, b = ranges[models.index(model)]
                Hm = 2 * p[a:b] - 1 if args.oracle_h else None
                row = segment_and_score(model, m, X[a:b], Hm, seg_options, categories)
                (seg_rows[T] if model.model_id in test_ids else every_rows[T]).append(row)

    print("\nedge level, H > 0 vs human boundaries (mean over folds)")
    print(f"{'T':>5}{'precision':>11}{'recall':>9}{'balanced err':>14}")
    for T in rounds:
        P, R, E = np.mean(edge_rows[T], axis=0)
        print(f"{T:>5}{P:>11.3f}{R:>9.3f}{E:>14.4f}")
    for T in segment_rounds:
        rows = seg_rows[T]
        print(f"\nsegmentation with T = {T}: mean 1 - Rand Index over {len(rows)} held-out models "
              f"= {100 * np.mean([r[2] for r in rows]):.2f}%  (median pipeline "
              f"{np.median([r[4] for r in rows]):.2f} s, mean segments {np.mean([r[3] for r in rows]):.1f})")
        by_category = {}
        for r in rows:
            by_category.setdefault(r[1], []).append(r[2])
        print("  " + "  ".join(f"{c} {100 * np.mean(v):.1f}" for c, v in sorted(by_category.items())))
        if args.every_model:
            pairs = rows + every_rows[T]
            print(f"  every fold model on every shared model ({len(pairs)} segmentations): "
                  f"mean 1 - RI {100 * np.mean([r[2] for r in pairs]):.2f}%")
        if args.per_model:
            with open(args.per_model, "w") as out:
                out.write("T\tid\tcategory\trand_index_error\tsegments\thuman_segments_median\n")
                for r in sorted(rows):
                    out.write(f"{T}\t{r[0]}\t{r[1]}\t{r[2]:.5f}\t{r[3]}\t{np.median(r[5]):g}\n")
    if args.every_model:
        shipped = load_model(None, feature_options)
        rows = [segment_and_score(model, shipped, X[a:b], None, seg_options, categories)
                for model, (a, b) in zip(models, ranges)]
        print(f"\nshipped default model ({shipped.rounds} rounds, trained on all of them) on every "
              f"shared model: mean 1 - RI {100 * np.mean([r[2] for r in rows]):.2f}%")
    return 0


def segment_and_score(model, boundary_model, X, H, seg_options, categories):
    """Segment one Princeton model (H from boundary_model on its features X unless H is given)
    and score it against its humans: (id, category, 1 - RI, segments, seconds, humans' counts)."""
    from meshseg.mesh import load_mesh
    mesh = load_mesh(model.mesh_path)
    start = time.perf_counter()
    if H is None:
        H = boundary_model.evaluate(np.ascontiguousarray(X))
    result = Segmenter(mesh.V, mesh.F, H=H).segment(**seg_options)
    seconds = time.perf_counter() - start
    truths = [read_labels(s, mesh.num_faces) for s in model.seg_paths]
    score = dict(_native.evaluate_segmentation(mesh.V, mesh.F, result.face_labels, truths))
    return (model.model_id, categories.get(model.model_id, "?"), score["rand_index_error"],
            result.num_segments, seconds, [len(np.unique(t)) for t in truths])


if __name__ == "__main__":
    sys.exit(main())
