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

--internal-test keeps the 19 models of bench/internal_test_models.txt (the last shared model of
each category, fixed before any choice was made) out of everything that chooses: the
cross-validation runs on the other 95 models (5 folds of one model per category: the
"chosen-on" figure), then a model trained on all 95 segments the 19 (the "untouched" figure).
Every report then prints both, and a table of the mean segment count per category against the
humans' mean (mean over a model's human segmentations, then over the category's models) and
their ratio, for the chosen-on CV, the untouched 19 and all 114 together (a chosen-on model's
count is its mean over the partition seeds), '*' marking the ratios outside 1.3x (issue 16).
--partition-seed takes a comma list (the repeated figure: the mean over those seeds).

Usage: bench/run_learning_cv.py [--rounds 10,25,50,100,200,300] [--segment-rounds 50,200]
    [--model-dir DIR] [--cache DIR] [--option NAME=VALUE] [--feature-option NAME=VALUE]
    [--per-model OUT.tsv] [--oracle-h] [--every-model] [--partition-seed S[,S...]]
    [--internal-test]
"""

import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))

from meshseg.cli_options import option_values  # noqa: E402
from meshseg import _native  # noqa: E402
from meshseg.evaluation import read_categories  # noqa: E402
from meshseg.features import edge_feature_names, feature_option_defaults  # noqa: E402
from meshseg.learning import princeton_models, read_labels, training_set  # noqa: E402
from meshseg.model import BoundaryModel, load_model, save_model  # noqa: E402
from meshseg.segmentation import Segmenter  # noqa: E402

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "princeton-seg")


INTERNAL_TEST = os.path.join(ROOT, "bench", "internal_test_models.txt")


def internal_test_ids():
    """The model ids of bench/internal_test_models.txt (first column; # starts a comment)."""
    with open(INTERNAL_TEST) as f:
        return {int(line.split()[0]) for line in f if line.strip() and not line.startswith("#")}


def fold_of_model(data_dir, seed=0, excluded=()):
    """Model id -> fold 1..n: its rank in its category (by index_in_category of categories.tsv,
    the `excluded` ids left out, so n = 6 - excluded per category), or with seed > 0 that rank
    through a seeded permutation of 1..n drawn per category."""
    import csv
    rows = []
    with open(os.path.join(data_dir, "categories.tsv")) as f:
        for row in csv.reader((l for l in f if not l.startswith("#")), delimiter="\t"):
            if int(row[0]) not in excluded:
                rows.append((int(row[0]), row[1], int(row[2])))
    rng = np.random.default_rng(seed)
    out = {}
    for category in sorted({c for _, c, _ in rows}):
        members = sorted((index, model_id) for model_id, c, index in rows if c == category)
        n = len(members)
        permutation = rng.permutation(n) + 1 if seed > 0 else np.arange(1, n + 1)
        for rank, (_, model_id) in enumerate(members):
            out[model_id] = int(permutation[rank])
    return out


def train_model(X, p, rows, T, feature_options, saved):
    """A T-round model on the rows `rows` of X, loaded from `saved` when that file exists."""
    if saved and os.path.exists(saved):
        return load_model(saved, feature_options)
    trained = _native.train_adaboost(np.ascontiguousarray(X[rows]), p[rows], {"rounds": T})
    model = BoundaryModel(trained["feature"], trained["threshold"], trained["polarity"],
                          trained["alpha"], edge_feature_names(),
                          {"feature_options": dict(feature_option_defaults(), **feature_options),
                           "feature_version": int(_native.FEATURE_VERSION)})
    if saved:
        save_model(model, saved)
    return model


COUNT_BOUND = 1.3  # issue 16 item 2: per category, our mean segment count within 1.3x the humans'


def category_counts(rows):
    """Category -> (our mean segment count, the humans' mean, ratio) over score rows; a model
    that appears in several rows (partition seeds) counts once, with its mean over them."""
    per_model = {}
    for r in rows:
        per_model.setdefault(r[0], (r[1], [], np.mean(r[5])))[1].append(r[3])
    by_category = {}
    for category, ours, humans in per_model.values():
        by_category.setdefault(category, []).append((np.mean(ours), humans))
    out = {}
    for category, v in by_category.items():
        ours, humans = np.mean([o for o, _ in v]), np.mean([h for _, h in v])
        out[category] = (ours, humans, ours / humans)
    return out


def outside(counts):
    """The categories whose ratio lies outside [1/COUNT_BOUND, COUNT_BOUND]."""
    return sorted(c for c, (_, _, q) in counts.items()
                  if not 1 / COUNT_BOUND <= q <= COUNT_BOUND)


def report(rows, title):
    """Print the mean 1 - RI of score rows, per category, and the mean segment counts against
    the humans' with the categories outside COUNT_BOUND (the per-category counts: count_table)."""
    print(f"{title}: mean 1 - Rand Index over {len(rows)} segmentations "
          f"= {100 * np.mean([r[2] for r in rows]):.2f}%  (median pipeline "
          f"{np.median([r[4] for r in rows]):.2f} s)")
    by_category = {}
    for r in rows:
        by_category.setdefault(r[1], []).append(r)
    print("  1 - RI: " + "  ".join(f"{c} {100 * np.mean([r[2] for r in v]):.1f}"
                                   for c, v in sorted(by_category.items())))
    counts = category_counts(rows)
    names = outside(counts)
    print(f"  segments: ours {np.mean([r[3] for r in rows]):.1f}, humans "
          f"{np.mean([np.mean(r[5]) for r in rows]):.1f} per model; categories outside "
          f"{COUNT_BOUND}x the humans' mean: {len(names)} of {len(counts)}"
          + (f" ({', '.join(names)})" if names else ""))


def count_table(columns):
    """Print per category ours / humans = ratio for each (name, rows) column, '*' marking the
    ratios outside [1/COUNT_BOUND, COUNT_BOUND]."""
    counts = [(name, category_counts(rows)) for name, rows in columns]
    width = 20
    print(f"  segments per model, ours/humans = ratio (* outside [1/{COUNT_BOUND}, {COUNT_BOUND}]):")
    print(("  " + f"{'':<10}" + "".join(f"{name:<{width}}" for name, _ in counts)).rstrip())
    marked = [set(outside(c)) for _, c in counts]
    for category in sorted(set().union(*(c.keys() for _, c in counts))):
        cells = []
        for (_, c), out in zip(counts, marked):
            if category not in c:
                cells.append(f"{'-':<{width}}")
                continue
            ours, humans, q = c[category]
            mark = "*" if category in out else ""
            cells.append(f"{f'{ours:.1f}/{humans:.1f} = {q:.2f}{mark}':<{width}}")
        print(("  " + f"{category:<10}" + "".join(cells)).rstrip())
    print(("  " + f"{'outside':<10}" + "".join(f"{len(out):<{width}}" for out in marked)).rstrip())


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", default="10,25,50,100,200,300")
    parser.add_argument("--segment-rounds", default="50,100,200")
    parser.add_argument("--folds", default=None, help="folds to run (default: all)")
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
    parser.add_argument("--partition-seed", default="0",
                        help="comma list: deal the models to the folds in a seeded order (0: by "
                             "index in category); fold models are saved per seed")
    parser.add_argument("--internal-test", action="store_true",
                        help="cross-validate on the 95 models outside bench/internal_test_models.txt "
                             "(chosen-on figure), and score those 19 with a model trained on the 95 "
                             "(untouched figure)")
    parser.add_argument("--no-untouched", action="store_true",
                        help="with --internal-test, skip the untouched figure")
    args = parser.parse_args()
    rounds = [int(r) for r in args.rounds.split(",")]
    segment_rounds = [int(r) for r in args.segment_rounds.split(",") if r]
    seeds = [int(s) for s in args.partition_seed.split(",")]
    T_max = max(rounds + segment_rounds)
    seg_options = option_values(args.option)
    feature_options = option_values(args.feature_option)
    if args.model_dir:
        os.makedirs(args.model_dir, exist_ok=True)

    models = princeton_models(DATA)
    untouched_ids = internal_test_ids() if args.internal_test else set()
    categories = read_categories(DATA)
    t = time.perf_counter()
    X, p, ranges, stats = training_set(models, args.cache, progress=True, **feature_options)
    print(f"features of {len(models)} models: {time.perf_counter() - t:.1f} s "
          f"({stats['meshes_from_cache']} from cache, {stats['feature_seconds_fresh']:.1f} s fresh)")
    row_model = np.concatenate([np.full(b - a, m.model_id) for m, (a, b) in zip(models, ranges)])
    untouched_rows = np.isin(row_model, list(untouched_ids))
    mode_tag = "_internal" if args.internal_test else ""

    def score(model, boundary_model):
        a, b = ranges[models.index(model)]
        Hm = 2 * p[a:b] - 1 if args.oracle_h else None
        return segment_and_score(model, boundary_model, X[a:b], Hm, seg_options, categories)

    edge_rows = {T: [] for T in rounds}
    seg_rows = {T: [] for T in segment_rounds}
    per_seed = {T: [] for T in segment_rounds}
    every_rows = {T: [] for T in segment_rounds}  # fold models on their training models
    for seed in seeds:
        position = fold_of_model(DATA, seed, untouched_ids)
        all_folds = sorted(set(position.values()))
        folds = [int(k) for k in args.folds.split(",")] if args.folds else all_folds
        seed_rows = {T: [] for T in segment_rounds}
        for k in folds:
            test_ids = {i for i, f in position.items() if f == k}
            test = np.isin(row_model, list(test_ids))
            t = time.perf_counter()
            seed_tag = f"_seed{seed}" if seed else ""
            saved = (os.path.join(args.model_dir, f"fold{k}_T{T_max}{seed_tag}{mode_tag}.json")
                     if args.model_dir else None)
            full = train_model(X, p, ~test & ~untouched_rows, T_max, feature_options, saved)
            print(f"seed {seed} fold {k}: {full.rounds} rounds on {int((~test & ~untouched_rows).sum())} "
                  f"edges in {time.perf_counter() - t:.1f} s")
            Xt, pt = np.ascontiguousarray(X[test]), p[test]
            for T in rounds:
                m = full.truncated(min(T, full.rounds))
                H = m.evaluate(Xt)
                chosen = H > 0
                precision = pt[chosen].sum() / max(chosen.sum(), 1)
                recall = pt[chosen].sum() / pt.sum()
                err = _native.weighted_training_error(m.feature, m.threshold, m.polarity, m.alpha,
                                                      X.shape[1], Xt, pt, True)
                edge_rows[T].append((precision, recall, err))
            for T in segment_rounds:
                m = full.truncated(min(T, full.rounds))
                for model in models:
                    if model.model_id in untouched_ids:
                        continue
                    if model.model_id not in test_ids and not args.every_model:
                        continue
                    row = score(model, m)
                    (seed_rows[T] if model.model_id in test_ids else every_rows[T]).append(row)
        for T in segment_rounds:
            seg_rows[T] += seed_rows[T]
            per_seed[T].append(100 * np.mean([r[2] for r in seed_rows[T]]))

    print("\nedge level, H > 0 vs human boundaries (mean over folds)")
    print(f"{'T':>5}{'precision':>11}{'recall':>9}{'balanced err':>14}")
    for T in rounds:
        P, R, E = np.mean(edge_rows[T], axis=0)
        print(f"{T:>5}{P:>11.3f}{R:>9.3f}{E:>14.4f}")
    untouched = {}
    if args.internal_test and not args.no_untouched:
        saved = (os.path.join(args.model_dir, f"internal95_T{T_max}.json") if args.model_dir else None)
        full = train_model(X, p, ~untouched_rows, T_max, feature_options, saved)
        for T in segment_rounds:
            m = full.truncated(min(T, full.rounds))
            untouched[T] = [score(model, m) for model in models if model.model_id in untouched_ids]
    for T in segment_rounds:
        rows = seg_rows[T]
        name = "chosen-on (CV on the 95)" if args.internal_test else "held out"
        print(f"\nsegmentation with T = {T}")
        report(rows, f"{name}, seeds {args.partition_seed}")
        if len(seeds) > 1:
            print("  per seed: " + " / ".join(f"{v:.2f}" for v in per_seed[T]))
        columns = [("chosen-on" if args.internal_test else "held out", rows)]
        if T in untouched:
            report(untouched[T], "untouched (19 internal test models, model trained on the 95)")
            n = len({r[0] for r in rows}) + len(untouched[T])
            columns += [("untouched", untouched[T]), (f"all {n}", rows + untouched[T])]
        count_table(columns)
        if args.every_model:
            pairs = rows + every_rows[T]
            print(f"  every fold model on every model it could see ({len(pairs)} segmentations): "
                  f"mean 1 - RI {100 * np.mean([r[2] for r in pairs]):.2f}%")
        if args.per_model:
            with open(args.per_model, "w") as out:
                out.write("T\tset\tid\tcategory\trand_index_error\tsegments\thuman_segments_median\n")
                for tag, rs in (("cv", rows), ("untouched", untouched.get(T, []))):
                    for r in sorted(rs):
                        out.write(f"{T}\t{tag}\t{r[0]}\t{r[1]}\t{r[2]:.5f}\t{r[3]}\t{np.median(r[5]):g}\n")
    if args.every_model:
        shipped = load_model(None, feature_options)
        rows = [score(model, shipped) for model in models]
        print(f"\nshipped default model ({shipped.rounds} rounds, trained on all of them) on every "
              f"shared model: mean 1 - RI {100 * np.mean([r[2] for r in rows]):.2f}%")
        if args.internal_test:
            report([r for r in rows if r[0] in untouched_ids],
                   "shipped default model on the 19 internal test models (its training set)")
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
