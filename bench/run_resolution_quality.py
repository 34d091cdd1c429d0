#!/usr/bin/python3
"""Quality at other resolutions: 1 - RI against the humans on subdivided and remeshed models.

For each shared Princeton model (../shared/data/princeton-seg) four meshes are segmented with
the defaults (features, H, Segmenter.segment(): what `meshseg segment` runs) and scored with the
project's metric (_native.evaluate_segmentation, as bench/run_learning_cv.py does) against every
human segmentation carried to the mesh's faces:
  original   the shipped mesh;
  sub4       each triangle into 4 at its edge midpoints (learning.subdivide_with_parents), a child
             face keeps its parent's labels;
  remesh1    CGAL isotropic remeshing to about the same face count, and
  remesh4    to about 4x (build/bench/bench_cgal_remesh; a new face takes the labels of the
             original face holding the closest point to its centroid);
  sub4h      (only with --variants) the subdivision segmented with H carried from the original
             (an edge's halves keep its H, an edge inside a parent face the mean of the two
             edges whose midpoints it joins): the segmentation stages alone, without the
             features' change with resolution.
Two boundary models, both reported: the shipped one on every model (trained on all 114:
in-sample, but original against new resolution is the comparison), and the model trained on
the 95 models outside bench/internal_test_models.txt on those 19 (untouched; made by
bench/run_learning_cv.py --internal-test --model-dir /tmp/gen-models). Per model it also gives
the Rand index error between our segmentation of the new mesh and our original one carried
to it (how much the result itself moves).

Chosen-on protocol (what choices are made on): --models chosen scores the 95 models outside
bench/internal_test_models.txt, each with the fold model of --fold-models that did not see it
(bench/run_learning_cv.py --internal-test --model-dir DIR, partition --partition-seed); source
"fold". --per-category N keeps the first N models of each category (index in category).
--feature-option computes the features with other parameters (the models must have been
trained with them; the shipped model is then left out).

Rows are appended to --tsv as they are made (a rerun skips the rows present: --fresh to start
over); the summary is printed from the whole file. A benchmark, not a test.

Usage: bench/run_resolution_quality.py [--models all|internal|ID,ID,...] [--variants
    original,sub4,remesh1,remesh4[,sub4h]] [--tsv FILE] [--work DIR] [--internal-model FILE]
    [--remesh-tool EXE] [--summary-only] [--fresh]
"""

import argparse
import csv
import os
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.join(ROOT, "bench"))

from meshseg import _native  # noqa: E402
from meshseg.evaluation import read_categories  # noqa: E402
from meshseg.features import edge_features  # noqa: E402
from meshseg.learning import (carry_face_labels, princeton_models, read_labels,  # noqa: E402
                              subdivide_with_parents)
from meshseg.mesh import load_mesh  # noqa: E402
from meshseg.model import load_model  # noqa: E402
from meshseg.segmentation import Segmenter  # noqa: E402
from meshseg.cli_options import option_values  # noqa: E402
from run_learning_cv import fold_of_model, internal_test_ids  # noqa: E402

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "princeton-seg")
VARIANTS = ["original", "sub4", "remesh1", "remesh4", "sub4h"]
COLUMNS = ["source", "id", "category", "variant", "vertices", "faces", "rand_index_error",
           "segments", "human_segments", "ri_error_vs_original", "seconds", "cpu_seconds",
           "border_edges"]


def index_in_category(data_dir):
    """model id -> index_in_category (third column of categories.tsv)."""
    with open(os.path.join(data_dir, "categories.tsv")) as f:
        rows = [r for r in csv.reader((l for l in f if not l.startswith("#")), delimiter="\t")]
    return {int(r[0]): int(r[2]) for r in rows if len(r) >= 3}


def rand_error(V, F, labels, truths):
    return dict(_native.evaluate_segmentation(V, F, labels, truths))["rand_index_error"]


def border_edge_count(F):
    """Edges used by exactly one face (0 for a closed mesh)."""
    e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    return int((counts == 1).sum())


def remesh(tool, mesh_path, factor, work):
    """(V, F, parent face per new face) of the CGAL remesh, cached in work/."""
    stem = os.path.join(work, f"{os.path.basename(mesh_path)[:-4]}_remesh{factor}")
    if not (os.path.exists(stem + ".off") and os.path.exists(stem + ".map")):
        out = subprocess.run([tool, mesh_path, stem + ".tmp.off", stem + ".tmp.map", str(factor)],
                             capture_output=True, text=True)
        if out.returncode != 0:
            raise RuntimeError(f"{tool} {mesh_path}: exit {out.returncode}: {out.stderr.strip()}")
        os.replace(stem + ".tmp.map", stem + ".map")
        os.replace(stem + ".tmp.off", stem + ".off")
    mesh = load_mesh(stem + ".off")  # the pipeline's own reader and checks
    parent = np.loadtxt(stem + ".map", dtype=np.int64).reshape(-1)
    if len(parent) != mesh.num_faces:
        raise RuntimeError(f"{stem}.map: {len(parent)} rows for {mesh.num_faces} faces")
    return mesh.V, mesh.F, parent


def run_model(model, variants, sources, categories, tool, work, done, write, feature_options=None):
    feature_options = feature_options or {}
    mesh = load_mesh(model.mesh_path)
    truths = [read_labels(s, mesh.num_faces) for s in model.seg_paths]
    humans = float(np.mean([len(np.unique(t)) for t in truths]))
    ours_original = {}
    for variant in variants:
        todo = [name for name in sources if (name, model.model_id, variant) not in done]
        if not todo:
            continue
        if variant == "original":
            V, F, parent = mesh.V, mesh.F, np.arange(mesh.num_faces)
        elif variant in ("sub4", "sub4h"):
            V, F, parent = subdivide_with_parents(mesh.V, mesh.F)
        else:
            try:
                V, F, parent = remesh(tool, model.mesh_path, int(variant[len("remesh"):]), work)
            except RuntimeError as e:  # reported, and the model left out of this variant's means
                print(f"remesh failed, {variant} of model {model.model_id} skipped: {e}", flush=True)
                continue
        V, F = np.ascontiguousarray(V, np.float64), np.ascontiguousarray(F, np.int32)
        carried = [carry_face_labels(t, parent) for t in truths]
        t, cpu = time.perf_counter(), time.process_time()
        if variant == "sub4h":  # the original's features; H carried to the subdivision below
            original = edge_features(np.ascontiguousarray(mesh.V, np.float64),
                                     np.ascontiguousarray(mesh.F, np.int32), **feature_options)
            X, carry = original.features, carried_h(mesh.V, original.edges, V, F)
        else:
            X, carry = edge_features(V, F, **feature_options).features, None
        feature_seconds, feature_cpu = time.perf_counter() - t, time.process_time() - cpu
        for name in todo:
            t, cpu = time.perf_counter(), time.process_time()
            H = sources[name].evaluate(X)
            result = Segmenter(V, F, H=H if carry is None else carry(H)).segment()
            seconds = feature_seconds + time.perf_counter() - t
            cpu_seconds = feature_cpu + time.process_time() - cpu
            labels = np.asarray(result.face_labels)
            if variant == "original":
                ours_original[name] = labels
            vs_original = (rand_error(V, F, labels, [carry_face_labels(ours_original[name], parent)])
                           if name in ours_original else float("nan"))
            write([name, model.model_id, categories.get(model.model_id, "?"), variant, len(V),
                   len(F), rand_error(V, F, labels, carried), result.num_segments, humans,
                   vs_original, seconds, cpu_seconds, border_edge_count(F)])


def carried_h(V, edges, V2, F2):
    """H of a mesh -> H of its subdivide_with_parents(): the two halves of an edge keep its value, an edge
    joining two midpoints (inside a parent face) the mean of those two edges' values."""
    n = len(V)
    E = np.sort(np.asarray(edges, np.int64), axis=1)
    index = {int(a) * n + int(b): i for i, (a, b) in enumerate(E)}
    # subdivide_with_parents() numbers the midpoint of the j-th sorted unique edge n + j.
    order = np.array(sorted(index.items()), dtype=np.int64)  # by key = the sorted unique edges
    parent_edge = order[:, 1]
    E2 = np.sort(np.asarray(_native.mesh_edges(V2, F2), np.int64), axis=1)

    def carry(H):
        H = np.asarray(H, np.float64)
        mid_h = H[parent_edge]  # H of the edge whose midpoint is vertex n + j
        a, b = E2[:, 0], E2[:, 1]
        return np.ascontiguousarray(np.where(a < n, mid_h[b - n],
                                             0.5 * (mid_h[np.maximum(a - n, 0)] + mid_h[b - n])))
    return carry


def _components(n, pairs):
    """Label of the connected component of each of n nodes joined by the rows of pairs."""
    label = np.arange(n)
    while True:  # hook every node and its root to the least label seen, then compress fully
        low = label.copy()
        np.minimum.at(low, pairs[:, 0], label[pairs[:, 1]])
        np.minimum.at(low, pairs[:, 1], label[pairs[:, 0]])
        np.minimum.at(low, label, low)
        while True:
            jumped = low[low]
            if np.array_equal(jumped, low):
                break
            low = jumped
        if np.array_equal(low, label):
            return label
        label = low


def manifold_report(F):
    """(edges not in exactly 2 faces, vertices whose faces form more than one fan, components)."""
    F = np.asarray(F, np.int64)
    nf = len(F)
    corner_v = F.reshape(-1)  # corner 3 f + k is vertex F[f, k]
    a = np.concatenate([F[:, 0], F[:, 1], F[:, 2]])
    b = np.concatenate([F[:, 1], F[:, 2], F[:, 0]])
    ca = np.concatenate([3 * np.arange(nf), 3 * np.arange(nf) + 1, 3 * np.arange(nf) + 2])
    cb = np.concatenate([3 * np.arange(nf) + 1, 3 * np.arange(nf) + 2, 3 * np.arange(nf)])
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    order = np.lexsort((hi, lo))
    lo, hi, ca, cb, a = lo[order], hi[order], ca[order], cb[order], a[order]
    key = lo * (F.max() + 1) + hi
    start = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    counts = np.diff(np.r_[start, len(key)])
    bad_edges = int((counts != 2).sum())
    i = start[counts == 2]
    j = i + 1
    # corners of the same vertex on the two faces of an edge belong to one fan
    same = a[i] == a[j]  # the two faces run the edge the same way (misoriented): match directly
    first = np.where(same, ca[j], cb[j])
    second = np.where(same, cb[j], ca[j])
    pairs = np.concatenate([np.column_stack([ca[i], first]), np.column_stack([cb[i], second])])
    fan = _components(3 * nf, pairs)
    used = np.unique(corner_v)
    fans = np.unique(np.column_stack([corner_v, fan]), axis=0)[:, 0]
    bad_vertices = int((np.bincount(fans)[used] > 1).sum())
    face_pairs = np.column_stack([ca[i] // 3, ca[j] // 3])
    components = len(np.unique(_components(nf, face_pairs)))
    return bad_edges, bad_vertices, components


def check_meshes(work):
    """Print the manifold report of every remeshed mesh kept in work/."""
    names = sorted(n for n in os.listdir(work) if n.endswith(".off") and ".tmp." not in n)
    total_bad = 0
    for name in names:
        mesh = load_mesh(os.path.join(work, name))
        bad_edges, bad_vertices, components = manifold_report(mesh.F)
        total_bad += bad_edges + bad_vertices
        print(f"{name}: faces {mesh.num_faces}, edges not in 2 faces {bad_edges}, "
              f"non-manifold vertices {bad_vertices}, components {components}")
    print(f"{len(names)} meshes, {total_bad} non-manifold edges and vertices in all")


def read_rows(path, int_columns=("id",), float_columns=tuple(COLUMNS[4:])):
    """The rows of a TSV written by a previous run (none when it does not exist), typed."""
    if not os.path.exists(path):
        return []
    with open(path) as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    for r in rows:
        for k in int_columns:
            r[k] = int(float(r[k]))
        for k in float_columns:
            r[k] = float(r[k])
    return rows


def summary(rows, variants):
    for source in sorted({r["source"] for r in rows}, key=lambda s: s != "shipped"):
        by = {(r["id"], r["variant"]): r for r in rows if r["source"] == source}
        ids = sorted({i for i, v in by if all((i, w) in by for w in variants)})
        if not ids:
            continue
        label = {"shipped": "shipped model (trained on all 114: in-sample)",
                 "internal95": "model trained on the 95 (untouched 19)",
                 "fold": "fold models on the chosen-on models they did not see"}.get(source, source)
        print(f"\n{label}: {len(ids)} models with every variant; mean 1 - RI (%) against the "
              f"carried humans")
        cats = sorted({by[(i, 'original')]["category"] for i in ids})
        head = f"{'category':<10}" + "".join(f"{v:>9}" for v in variants) + "".join(
            f"{'d ' + v:>11}" for v in variants[1:])
        print(head)

        def line(name, members):
            means = [100 * np.mean([by[(i, v)]["rand_index_error"] for i in members]) for v in variants]
            print(f"{name:<10}" + "".join(f"{m:>9.2f}" for m in means) +
                  "".join(f"{m - means[0]:>+11.2f}" for m in means[1:]))
        for c in cats:
            line(c, [i for i in ids if by[(i, "original")]["category"] == c])
        line("overall", ids)
        parts = []
        for v in variants[1:]:
            d = 100 * np.array([by[(i, v)]["rand_index_error"] - by[(i, "original")]["rand_index_error"]
                                for i in ids])
            se = d.std(ddof=1) / np.sqrt(len(d)) if len(d) > 1 else float("nan")
            parts.append(f"{v} {d.mean():+.2f} +- {se:.2f} ({(d < -0.1).sum()} better, "
                         f"{(d > 0.1).sum()} worse by > 0.1)")
        print("paired difference to the original, mean +- standard error (points): " + "; ".join(parts))
        print("segments per model (humans "
              f"{np.mean([by[(i, 'original')]['human_segments'] for i in ids]):.1f}): " + "  ".join(
                  f"{v} {np.mean([by[(i, v)]['segments'] for i in ids]):.1f}" for v in variants))
        print("1 - RI of ours on the new mesh against ours on the original carried (%): " + "  ".join(
            f"{v} {100 * np.nanmean([by[(i, v)]['ri_error_vs_original'] for i in ids]):.2f}"
            for v in variants[1:]))
        print("faces (sum): " + "  ".join(f"{v} {int(sum(by[(i, v)]['faces'] for i in ids))}"
                                          for v in variants) +
              "; meshes with border edges: " + "  ".join(
                  f"{v} {sum(by[(i, v)]['border_edges'] > 0 for i in ids)}" for v in variants))
        print("seconds (features + H + segment, summed; wall / CPU): " + "  ".join(
            f"{v} {sum(by[(i, v)]['seconds'] for i in ids):.0f}/"
            f"{sum(by[(i, v)]['cpu_seconds'] for i in ids):.0f}" for v in variants))
        worst = sorted(ids, key=lambda i: -max(abs(by[(i, v)]["rand_index_error"] -
                                                    by[(i, "original")]["rand_index_error"])
                                               for v in variants[1:]))[:8]
        print("largest per-model changes (id category: 1 - RI % per variant, segments):")
        for i in worst:
            print(f"  {i:>4} {by[(i, 'original')]['category']:<10}" + "  ".join(
                f"{v} {100 * by[(i, v)]['rand_index_error']:.1f} ({int(by[(i, v)]['segments'])})"
                for v in variants))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--models", default="all",
                        help="all, internal, chosen (the 95 others, with --fold-models), or a comma "
                             "list of ids")
    parser.add_argument("--fold-models", default=None,
                        help="directory of the fold models of bench/run_learning_cv.py "
                             "--internal-test --rounds 50 --segment-rounds 50 --model-dir DIR: "
                             "every chosen-on model is also scored with the fold model that did "
                             "not see it (source fold)")
    parser.add_argument("--partition-seed", type=int, default=0,
                        help="the partition of the fold models (default 0)")
    parser.add_argument("--per-category", type=int, default=0,
                        help="keep the first N models of each category (0: all)")
    parser.add_argument("--feature-option", action="append", default=[],
                        help="feature option NAME=VALUE (repeatable; the models must be trained "
                             "with it; the shipped model is then left out)")
    parser.add_argument("--variants", default=",".join(VARIANTS[:4]),
                        help="original first; sub4h (not by default) segments the subdivision "
                             "with H carried from the original (the stages alone, no features)")
    parser.add_argument("--tsv", default="/tmp/resquality/rows.tsv")
    parser.add_argument("--work", default="/tmp/resquality/meshes", help="remeshed meshes kept here")
    parser.add_argument("--internal-model", default="/tmp/gen-models/internal95_T50.json",
                        help="model trained on the 95 (bench/run_learning_cv.py --internal-test "
                             "--rounds 50 --segment-rounds 50 --model-dir /tmp/gen-models)")
    parser.add_argument("--remesh-tool", default=os.path.join(ROOT, "build", "bench", "bench_cgal_remesh"))
    parser.add_argument("--summary-only", action="store_true")
    parser.add_argument("--check-meshes", action="store_true",
                        help="print whether every remeshed mesh in --work is closed and manifold, "
                             "and its components, then exit")
    parser.add_argument("--fresh", action="store_true", help="discard the rows of --tsv first")
    args = parser.parse_args()
    if args.check_meshes:
        check_meshes(args.work)
        return 0
    variants = args.variants.split(",")
    if variants[0] != "original" or set(variants) - set(VARIANTS):
        parser.error(f"--variants: original first, then any of {VARIANTS[1:]}")
    os.makedirs(args.work, exist_ok=True)
    os.makedirs(os.path.dirname(os.path.abspath(args.tsv)), exist_ok=True)
    if args.fresh and os.path.exists(args.tsv):
        os.remove(args.tsv)
    if not args.summary_only:
        internal = internal_test_ids()
        models = princeton_models(DATA)
        if args.models == "internal":
            models = [m for m in models if m.model_id in internal]
        elif args.models == "chosen":
            models = [m for m in models if m.model_id not in internal]
        elif args.models != "all":
            wanted = {int(i) for i in args.models.split(",")}
            models = [m for m in models if m.model_id in wanted]
        # The untouched 19 first, then round-robin over the categories (index in category, id),
        # so that a run stopped early still covers every category.
        rank = index_in_category(DATA)
        models.sort(key=lambda m: (m.model_id not in internal, rank.get(m.model_id, 99), m.model_id))
        categories = read_categories(DATA)
        if args.per_category:
            kept, count = [], {}
            for m in models:
                c = categories.get(m.model_id, "?")
                if count.get(c, 0) < args.per_category:
                    kept.append(m)
                    count[c] = count.get(c, 0) + 1
            models = kept
        feature_options = option_values(args.feature_option)
        shipped = None if feature_options else load_model(None)
        internal_model = (load_model(args.internal_model, feature_options)
                          if any(m.model_id in internal for m in models) else None)
        fold = fold_of_model(DATA, args.partition_seed, internal) if args.fold_models else {}
        seed_tag = f"_seed{args.partition_seed}" if args.partition_seed else ""
        fold_models = {}
        done = {(r["source"], r["id"], r["variant"]) for r in read_rows(args.tsv)}
        new_file = not os.path.exists(args.tsv)
        with open(args.tsv, "a") as out:
            if new_file:
                out.write("\t".join(COLUMNS) + "\n")

            def write(row):
                out.write("\t".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in row) + "\n")
                out.flush()
                print(" ".join(str(x) if not isinstance(x, float) else f"{x:.4g}" for x in row), flush=True)
            start = time.perf_counter()
            for k, model in enumerate(models):
                sources = {"shipped": shipped} if shipped is not None else {}
                if model.model_id in internal:
                    sources["internal95"] = internal_model
                elif model.model_id in fold:
                    k = fold[model.model_id]
                    if k not in fold_models:
                        fold_models[k] = load_model(os.path.join(
                            args.fold_models, f"fold{k}_T50{seed_tag}_internal.json"), feature_options)
                    sources["fold"] = fold_models[k]
                run_model(model, variants, sources, categories, args.remesh_tool, args.work, done,
                          write, feature_options)
                print(f"[{k + 1}/{len(models)}] model {model.model_id} done, "
                      f"{time.perf_counter() - start:.0f} s", flush=True)
    summary(read_rows(args.tsv), variants)
    return 0


if __name__ == "__main__":
    sys.exit(main())
