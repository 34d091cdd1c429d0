"""Evaluation on a Princeton-layout directory (thesis chapter 3, SPEC 5): segment every model in
parallel processes, write PRED_DIR/N.seg, and score each against its human segmentations with
Rand Index, Cut Discrepancy, Hamming (Rm, Rf), GCE, LCE, Overlap, 3D-PRI and 3D-NPRI."""

import csv
import multiprocessing
import os

import numpy as np

from . import _native
from .progress import Stopwatch

# (name, column heading) of every metric, in report order, from the C++ table.
METRICS = tuple(name for name, _ in _native.segmentation_metrics())
SHORT = dict(_native.segmentation_metrics())


def read_categories(data_dir):
    """model id -> category name, from categories.tsv when present."""
    path = os.path.join(data_dir, "categories.tsv")
    out = {}
    if os.path.exists(path):
        with open(path) as f:
            for row in csv.reader((line for line in f if not line.startswith("#")), delimiter="\t"):
                if len(row) >= 2:
                    out[int(row[0])] = row[1]
    return out


def evaluate_one(task):
    """Segment one model, write its .seg, score it (a worker of evaluate() and of `batch evaluate`).
    task = (model_id, mesh_path, seg_paths, model_path, out_dir, cache_dir, threads, options)."""
    from .learning import cached_mesh_features, read_labels
    from .model import load_model
    from .segmentation import Segmenter, write_seg

    model_id, mesh_path, seg_paths, model_path, out_dir, cache_dir, threads, options = task
    if threads:
        _native.set_max_threads(threads)
    timer = Stopwatch()
    mesh, edges, X, _ = cached_mesh_features(mesh_path, cache_dir)
    features_seconds = timer.restart()
    model = load_model(model_path)
    timer.restart()
    H = model.evaluate(X)
    h_seconds = timer.restart()
    result = Segmenter(mesh.V, mesh.F, H=H).segment(**options)
    pipeline_seconds = timer.restart()
    write_seg(os.path.join(out_dir, f"{model_id}.seg"), result.face_labels)
    truths = [read_labels(p, mesh.num_faces) for p in seg_paths]
    scores = dict(_native.evaluate_segmentation(mesh.V, mesh.F, result.face_labels, truths))
    # The 3D-NPRI baseline: a random region-growing segmentation with as many segments as the
    # humans made on average (thesis 3.3.4), scored the same way.
    segments = max(1, int(round(np.mean([len(np.unique(t)) for t in truths]))))
    random_labels = _native.random_region_growing_segmentation(mesh.V, mesh.F, segments, model_id)
    random_pri = dict(_native.evaluate_segmentation(mesh.V, mesh.F, random_labels, truths))["pri"]
    return {
        "id": model_id,
        "segments": int(result.num_segments),
        "warnings": len(result.warnings),
        "scores": scores,
        "random_pri": random_pri,
        "seconds": {"features": features_seconds, "boundary_function": h_seconds,
                    "pipeline": pipeline_seconds, **result.seconds},
    }


def evaluate(data_dir, out_dir, ids=None, model=None, jobs=None, cache_dir=None, progress=True,
             **options):
    """Segment and score every model; returns (rows, summary). rows: one dict per model."""
    from .learning import princeton_models
    from .model import DEFAULT_MODEL_PATH, load_model
    from .progress import ProgressBar

    model_path = os.path.abspath(model) if model else DEFAULT_MODEL_PATH
    load_model(model_path)  # fail early, in the parent, on a bad model file
    models = princeton_models(data_dir, ids)
    os.makedirs(out_dir, exist_ok=True)
    jobs = jobs or min(len(models), os.cpu_count() or 1)
    threads = max(1, (os.cpu_count() or 1) // jobs)
    tasks = [(m.model_id, m.mesh_path, m.seg_paths, model_path, out_dir, cache_dir, threads, options)
             for m in models]
    rows = []
    with ProgressBar(len(tasks), "evaluate", stream=None) if progress else _Null() as bar:
        if jobs == 1:
            for task in tasks:
                rows.append(evaluate_one(task))
                bar.advance(f"model {task[0]}")
        else:
            with multiprocessing.get_context("spawn").Pool(jobs) as pool:
                for row in pool.imap_unordered(evaluate_one, tasks):
                    rows.append(row)
                    bar.advance(f"model {row['id']}")
    rows.sort(key=lambda r: r["id"])
    expected_pri = float(np.mean([r["random_pri"] for r in rows]))
    for r in rows:
        r["scores"]["npri"] = (r["scores"]["pri"] - expected_pri) / (1.0 - expected_pri)
    categories = read_categories(data_dir)
    for r in rows:
        r["category"] = categories.get(r["id"], "all")
    return rows, {"expected_pri": expected_pri}


class _Null:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def advance(self, *args, **kwargs):
        pass


def format_table(rows, summary):
    """Per-category and overall means of every metric, and the time per model."""
    groups = {}
    for r in rows:
        groups.setdefault(r["category"], []).append(r)
    header = f"{'category':<11}{'n':>4}" + "".join(f"{SHORT[m]:>8}" for m in METRICS) + \
        f"{'segs':>6}{'sec':>7}"
    lines = [header, "-" * len(header)]

    def line(name, members):
        cells = []
        for m in METRICS:
            values = np.array([r["scores"][m] for r in members], dtype=float)
            finite = values[np.isfinite(values)]
            cells.append(f"{finite.mean():8.3f}" if len(finite) else f"{'inf':>8}")
        seconds = np.median([r["seconds"]["features"] + r["seconds"]["boundary_function"]
                             + r["seconds"]["pipeline"] for r in members])
        segs = np.mean([r["segments"] for r in members])
        return f"{name:<11}{len(members):>4}" + "".join(cells) + f"{segs:6.1f}{seconds:7.2f}"

    for name in sorted(groups):
        lines.append(line(name, groups[name]))
    lines.append("-" * len(header))
    lines.append(line("all", rows))
    lines.append(f"E[PRI] of random segmentations (NPRI baseline): {summary['expected_pri']:.4f}; "
                 f"sec = median features + H + pipeline per model")
    return "\n".join(lines)
