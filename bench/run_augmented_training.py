#!/usr/bin/python3
"""Boundary model trained on augmented data: the training models at other resolutions too.

Issue 15 item 2 by issue 16 item 3's route. Every training model also enters the AdaBoost
training set as derived meshes whose faces carry its human labels (learning.carry_face_labels):
  sub4     each triangle into 4 at its edge midpoints (learning.subdivide_with_parents);
  remesh1  CGAL isotropic remeshing to about the same face count, and
  remesh4  to about 4x (bench/run_resolution_quality.remesh: build/bench/bench_cgal_remesh,
           a new face takes the labels of the original face closest to its centroid);
  noise    the original with every vertex moved by a seeded Gaussian of --noise x the mean edge
           length per axis (same faces).
(The 33 features use no direction of space, so a rotated copy adds nothing and is not offered.)
A derived mesh's rows are a seeded random subset of at most --fraction x its source's edge
count (learning.derived_mesh_samples), so that each copy weighs about as much as its source.

Two figures per augmentation (--augment, comma list of '+'-joined variants, 'none' = the
original training set):
  chosen-on  5-fold cross-validation on the 95 models outside bench/internal_test_models.txt
             (folds of bench/run_learning_cv.fold_of_model, --partition-seed), each fold's
             model trained on the other four folds' models and their augmentations, scored on
             the held-out models' original and derived meshes (--cv-variants);
  untouched  a model trained on the 95 and their augmentations, scored on the 19 internal
             test models' original and derived meshes (--untouched-variants), as
             bench/run_resolution_quality.py does.
Score: _native.evaluate_segmentation's rand_index_error against every human segmentation
carried to the mesh's faces, segmentation with the defaults (Segmenter.segment()).

Features of every derived mesh are cached in --work/cache (the originals' in --cache, shared
with run_learning_cv.py); models are saved in --work/models and reused; scored rows are
appended to --tsv as they are made (a rerun resumes; --fresh starts over).
--save-model OUT trains one model on all 114 models plus the first --augment's copies (no
scoring): a candidate, never written into the package.

Usage: bench/run_augmented_training.py [--augment none,remesh1+remesh4+sub4] [--rounds 50]
    [--fraction 1.0] [--noise 0.1] [--partition-seed 0] [--cv-variants original,remesh1,remesh4]
    [--untouched-variants original,sub4,remesh1,remesh4] [--skip cv|untouched] [--tsv FILE]
    [--work DIR] [--cache DIR] [--summary-only] [--fresh] [--save-model OUT.json]
"""

import argparse
import csv
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.join(ROOT, "bench"))

from meshseg import _native  # noqa: E402
from meshseg.evaluation import read_categories  # noqa: E402
from meshseg.features import edge_feature_names, feature_option_defaults  # noqa: E402
from meshseg.learning import (cached_mesh_features, carry_face_labels,  # noqa: E402
                              derived_mesh_samples, princeton_models, read_labels,
                              subdivide_with_parents)
from meshseg.mesh import load_mesh  # noqa: E402
from meshseg.model import BoundaryModel, load_model, save_model  # noqa: E402
from meshseg.segmentation import Segmenter  # noqa: E402
from run_learning_cv import fold_of_model, internal_test_ids  # noqa: E402
from run_resolution_quality import read_rows as resolution_rows, remesh  # noqa: E402

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "princeton-seg")
DERIVED = ["sub4", "remesh1", "remesh4", "noise"]
COLUMNS = ["augment", "protocol", "fold", "id", "category", "variant", "faces",
           "rand_index_error", "segments", "human_segments", "seconds"]


class Data:
    """Meshes, carried labels and features of the models' original and derived meshes."""

    def __init__(self, models, args):
        self.by_id = {m.model_id: m for m in models}
        self.args = args
        self.cache_dir = os.path.join(args.work, "cache")
        os.makedirs(self.cache_dir, exist_ok=True)
        self._meshes = {}

    def truths(self, model_id):
        m = self.by_id[model_id]
        mesh = load_mesh(m.mesh_path)
        return mesh, [read_labels(s, mesh.num_faces) for s in m.seg_paths]

    def mesh(self, model_id, variant):
        """(V, F, parent) of a variant, or None when the remesher failed on it."""
        m = self.by_id[model_id]
        mesh = load_mesh(m.mesh_path)
        if variant == "original":
            return mesh.V, mesh.F, np.arange(mesh.num_faces)
        if variant == "sub4":
            return subdivide_with_parents(mesh.V, mesh.F)
        if variant == "noise":
            E = np.asarray(_native.mesh_edges(np.ascontiguousarray(mesh.V, np.float64),
                                              np.ascontiguousarray(mesh.F, np.int32)))
            mean_edge = np.linalg.norm(mesh.V[E[:, 0]] - mesh.V[E[:, 1]], axis=1).mean()
            rng = np.random.default_rng(model_id)
            return (mesh.V + rng.normal(scale=self.args.noise * mean_edge, size=mesh.V.shape),
                    mesh.F, np.arange(mesh.num_faces))
        try:
            return remesh(self.args.remesh_tool, m.mesh_path, int(variant[len("remesh"):]),
                          self.args.remesh_work)
        except RuntimeError as e:
            print(f"remesh failed, {variant} of model {model_id} left out: {e}", flush=True)
            return None

    def features(self, model_id, variant):
        """(V, F, parent, X, p) of a variant (all edges), or None; features cached on disk."""
        tag = f"_{self.args.noise:g}" if variant == "noise" else ""
        path = os.path.join(self.cache_dir, f"{model_id}_{variant}{tag}.npz")
        if variant == "original":
            m = self.by_id[model_id]
            mesh, _, X, _ = cached_mesh_features(m.mesh_path, self.args.cache)
            _, truths = self.truths(model_id)
            p = _native.edge_boundary_probability(mesh.V, mesh.F, truths)
            return mesh.V, mesh.F, np.arange(mesh.num_faces), X, p
        got = self.mesh(model_id, variant)
        if got is None:
            return None
        V, F, parent = got
        V, F = np.ascontiguousarray(V, np.float64), np.ascontiguousarray(F, np.int32)
        if os.path.exists(path):
            with np.load(path) as d:
                if int(d["feature_version"]) == int(_native.FEATURE_VERSION) and len(d["p"]) == len(d["X"]):
                    return V, F, parent, d["X"], d["p"]
        _, truths = self.truths(model_id)
        X, p = derived_mesh_samples(V, F, parent, truths)
        tmp = path + f".{os.getpid()}.tmp.npz"
        np.savez(tmp, X=X, p=p, feature_version=int(_native.FEATURE_VERSION))
        os.replace(tmp, path)
        return V, F, parent, X, p

    def training_rows(self, model_id, variant):
        """(X, p) rows this variant adds to a training set: all edges of the original, a
        seeded subset of at most fraction x the original's edge count of a derived mesh."""
        got = self.features(model_id, variant)
        if got is None:
            return None
        V, F, parent, X, p = got
        if variant == "original":
            return X, p
        n = len(self.features(model_id, "original")[4]) if self.args.fraction != 0 else 0
        max_rows = int(round(self.args.fraction * n))
        if len(p) > max_rows:
            keep = np.sort(np.random.default_rng(model_id).choice(len(p), max_rows, replace=False))
            X, p = X[keep], p[keep]
        return X, p


def training_pool(data, ids, augment):
    """{model id: [(X, p) per variant]} of the original and the augmentations."""
    pool = {}
    t = time.perf_counter()
    for k, i in enumerate(sorted(ids)):
        pool[i] = [r for r in (data.training_rows(i, v) for v in ["original"] + augment) if r is not None]
        if (k + 1) % 10 == 0:
            print(f"  training rows of {k + 1}/{len(ids)} models, {time.perf_counter() - t:.0f} s",
                  flush=True)
    return pool


def train(pool, ids, rounds, saved):
    if os.path.exists(saved):
        return load_model(saved)
    parts = [r for i in sorted(ids) for r in pool[i]]
    X = np.ascontiguousarray(np.vstack([x for x, _ in parts]))
    p = np.ascontiguousarray(np.concatenate([q for _, q in parts]))
    t, cpu = time.perf_counter(), time.process_time()
    trained = _native.train_adaboost(X, p, {"rounds": rounds})
    print(f"  trained {rounds} rounds on {len(p)} rows of {len(ids)} models in "
          f"{time.perf_counter() - t:.1f} s ({time.process_time() - cpu:.1f} s CPU)", flush=True)
    model = BoundaryModel(trained["feature"], trained["threshold"], trained["polarity"],
                          trained["alpha"], edge_feature_names(),
                          {"feature_options": feature_option_defaults(),
                           "feature_version": int(_native.FEATURE_VERSION),
                           "ids": sorted(int(i) for i in ids), "num_edges": int(len(p)),
                           "adaboost_options": {"rounds": rounds}})
    save_model(model, saved)
    return model


def score(data, model, model_id, variant):
    """(faces, 1 - RI, segments, humans' mean segment count, seconds) or None."""
    got = data.features(model_id, variant)
    if got is None:
        return None
    V, F, parent, X, _ = got
    _, truths = data.truths(model_id)
    carried = [carry_face_labels(t, parent) for t in truths]
    t = time.perf_counter()
    result = Segmenter(V, F, H=model.evaluate(np.ascontiguousarray(X))).segment()
    seconds = time.perf_counter() - t
    err = dict(_native.evaluate_segmentation(V, F, np.asarray(result.face_labels), carried))
    return (len(F), err["rand_index_error"], result.num_segments,
            float(np.mean([len(np.unique(t)) for t in truths])), seconds)


def read_rows(path):
    return resolution_rows(path, int_columns=("fold", "id", "faces", "segments"),
                           float_columns=("rand_index_error", "human_segments", "seconds"))


def summary(rows):
    configs = []
    for r in rows:
        if r["augment"] not in configs:
            configs.append(r["augment"])
    for protocol, title in (("cv", "chosen-on: 5-fold CV on the 95"),
                            ("untouched", "untouched: the 19, model trained on the 95")):
        sel = [r for r in rows if r["protocol"] == protocol]
        if not sel:
            continue
        variants = []
        for r in sel:
            if r["variant"] not in variants:
                variants.append(r["variant"])
        print(f"\n{title}: mean 1 - RI (%) against the carried humans; paired difference to the "
              f"original ± standard error; segments per model")
        for config in configs:
            by = {(r["id"], r["variant"]): r for r in sel if r["augment"] == config}
            if not by:
                continue
            ids = sorted({i for i, v in by if all((i, w) in by for w in variants)})
            if not ids:
                continue
            cells = []
            for v in variants:
                e = np.array([by[(i, v)]["rand_index_error"] for i in ids])
                cell = f"{v} {100 * e.mean():.2f}"
                if v != "original":
                    d = 100 * (e - np.array([by[(i, 'original')]["rand_index_error"] for i in ids]))
                    cell += f" ({d.mean():+.2f} ± {d.std(ddof=1) / np.sqrt(len(d)):.2f})"
                cell += f" [{np.mean([by[(i, v)]['segments'] for i in ids]):.1f}]"
                cells.append(cell)
            print(f"  {config:<28} {len(ids):>3} models: " + "; ".join(cells))
        base = {(r["id"], r["variant"]): r for r in sel if r["augment"] == configs[0]}
        for config in configs[1:]:
            by = {(r["id"], r["variant"]): r for r in sel if r["augment"] == config}
            cells = []
            for v in variants:
                both = sorted(i for i, w in by if w == v and (i, v) in base)
                if len(both) < 2:
                    continue
                d = 100 * np.array([by[(i, v)]["rand_index_error"] - base[(i, v)]["rand_index_error"]
                                    for i in both])
                cells.append(f"{v} {d.mean():+.2f} ± {d.std(ddof=1) / np.sqrt(len(d)):.2f} "
                             f"({len(both)})")
            if cells:
                print(f"  {config} against {configs[0]}, paired on the same meshes: " + "; ".join(cells))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--augment", default="none,remesh1+remesh4+sub4",
                        help="comma list of '+'-joined variants among " + ", ".join(DERIVED) +
                             ", or none")
    parser.add_argument("--rounds", type=int, default=50)
    parser.add_argument("--fraction", type=float, default=1.0,
                        help="rows of a derived mesh: at most this x its source's edge count")
    parser.add_argument("--noise", type=float, default=0.1,
                        help="noise variant: Gaussian per axis, x the mean edge length")
    parser.add_argument("--partition-seed", type=int, default=0)
    parser.add_argument("--cv-variants", default="original,remesh1,remesh4")
    parser.add_argument("--untouched-variants", default="original,sub4,remesh1,remesh4")
    parser.add_argument("--skip", default="", help="cv or untouched: leave that protocol out")
    parser.add_argument("--tsv", default="/tmp/augment/rows.tsv")
    parser.add_argument("--work", default="/tmp/augment")
    parser.add_argument("--cache", default="/tmp/gen-cache", help="the originals' feature cache")
    parser.add_argument("--remesh-work", default="/tmp/resquality/meshes",
                        help="remeshed meshes (shared with run_resolution_quality.py)")
    parser.add_argument("--remesh-tool", default=os.path.join(ROOT, "build", "bench", "bench_cgal_remesh"))
    parser.add_argument("--summary-only", action="store_true")
    parser.add_argument("--fresh", action="store_true")
    parser.add_argument("--save-model", default=None,
                        help="train on all 114 + the first --augment's copies, save here, exit")
    args = parser.parse_args()
    configs = [c.split("+") if c != "none" else [] for c in args.augment.split(",")]
    for c in configs:
        if set(c) - set(DERIVED):
            parser.error(f"--augment: unknown variant in {'+'.join(c)} (choose from {DERIVED})")
    os.makedirs(os.path.join(args.work, "models"), exist_ok=True)
    os.makedirs(os.path.dirname(os.path.abspath(args.tsv)), exist_ok=True)
    models = princeton_models(DATA)
    data = Data(models, args)

    def config_name(c):
        name = "+".join(c) if c else "none"
        if "noise" in c:
            name += f"@{args.noise:g}"
        return name + (f"/f{args.fraction:g}" if c and args.fraction != 1.0 else "")

    if args.save_model:
        c = configs[0]
        print(f"training on all {len(models)} models + {config_name(c)}", flush=True)
        ids = [m.model_id for m in models]
        pool = training_pool(data, ids, c)
        if os.path.exists(args.save_model):
            os.remove(args.save_model)
        model = train(pool, ids, args.rounds, args.save_model)
        model.training["augment"] = config_name(c)
        save_model(model, args.save_model)
        print(f"saved {args.save_model}")
        return 0
    if args.fresh and os.path.exists(args.tsv):
        os.remove(args.tsv)
    if not args.summary_only:
        untouched = internal_test_ids()
        categories = read_categories(DATA)
        ninety_five = sorted(m.model_id for m in models if m.model_id not in untouched)
        position = fold_of_model(DATA, args.partition_seed, untouched)
        done = {(r["augment"], r["protocol"], r["id"], r["variant"]) for r in read_rows(args.tsv)}
        new_file = not os.path.exists(args.tsv)
        with open(args.tsv, "a") as out:
            if new_file:
                out.write("\t".join(COLUMNS) + "\n")
            start = time.perf_counter()
            for c in configs:
                name = config_name(c)
                tag = name.replace("/", "_").replace("@", "_")
                print(f"augmentation {name}", flush=True)
                pool = training_pool(data, ninety_five, c)
                jobs = []
                if "cv" not in args.skip:
                    for k in sorted(set(position.values())):
                        test = [i for i in ninety_five if position[i] == k]
                        jobs.append(("cv", k, [i for i in ninety_five if position[i] != k], test,
                                     args.cv_variants.split(","),
                                     f"{tag}_fold{k}_seed{args.partition_seed}_T{args.rounds}.json"))
                if "untouched" not in args.skip:
                    jobs.append(("untouched", 0, ninety_five, sorted(untouched),
                                 args.untouched_variants.split(","), f"{tag}_internal95_T{args.rounds}.json"))
                for protocol, k, train_ids, test_ids, variants, file in jobs:
                    todo = [(i, v) for i in test_ids for v in variants
                            if (name, protocol, i, v) not in done]
                    if not todo:
                        continue
                    model = train(pool, train_ids, args.rounds, os.path.join(args.work, "models", file))
                    for i, v in todo:
                        got = score(data, model, i, v)
                        if got is None:
                            continue
                        row = [name, protocol, k, i, categories.get(i, "?"), v, *got]
                        out.write("\t".join(f"{x:.6g}" if isinstance(x, float) else str(x)
                                            for x in row) + "\n")
                        out.flush()
                    print(f"  {name} {protocol} fold {k}: {len(todo)} rows, "
                          f"{time.perf_counter() - start:.0f} s", flush=True)
                del pool
    summary(read_rows(args.tsv))
    return 0


if __name__ == "__main__":
    sys.exit(main())
