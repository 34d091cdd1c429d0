"""Learning the boundary-edge function (thesis 4.3.1, SPEC 3): ground truth from Princeton-layout
data, cached per-mesh features, AdaBoost in C++, and the command-line `train` / `classify`."""

import glob
import hashlib
import json
import os
import re
import time
from dataclasses import dataclass

import numpy as np

from . import _native
from .features import edge_feature_names, edge_features, feature_option_defaults
from .mesh import load_mesh
from .model import BoundaryModel, load_model, save_model
from .progress import ProgressBar


def default_cache_dir():
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "meshseg", "features")


def read_labels(path, expected_count=None):
    """One integer label per line (Princeton .seg: one per face; vertex label files: one per
    vertex). ValueError for a missing file, a non-integer line or a wrong count."""
    labels = _native.read_label_file(os.fspath(path))
    if expected_count is not None and len(labels) != expected_count:
        raise ValueError(f"{path}: {len(labels)} labels, but the mesh has {expected_count} "
                         f"(the label file does not match its mesh)")
    return labels


def edge_boundary_probability(V, F, face_labelings=(), vertex_labelings=()):
    """p(e): fraction of the human segmentations in which edge e separates two labels."""
    from ._arrays import as_faces, as_vertices

    V, F = as_vertices(V), as_faces(F)
    if face_labelings and vertex_labelings:
        raise ValueError("give face labelings or vertex labelings, not both")
    if vertex_labelings:
        return _native.edge_boundary_probability_from_vertex_labels(
            V, F, [np.asarray(l, np.int32) for l in vertex_labelings])
    return _native.edge_boundary_probability(V, F, [np.asarray(l, np.int32) for l in face_labelings])


# ---- augmented training data: the same surface at other resolutions -----------------------

def carry_face_labels(labels, parent):
    """Face labels of a derived mesh (a subdivision, a remeshing) from its source mesh's: new
    face i takes labels[parent[i]], parent[i] being the source face it lies on. ValueError when
    parent holds an index outside the source's faces."""
    labels = np.asarray(labels)
    parent = np.asarray(parent)
    if labels.ndim != 1 or parent.ndim != 1:
        raise ValueError("carry_face_labels: labels and parent must be 1-D (one entry per face)")
    if not np.issubdtype(parent.dtype, np.integer):
        raise ValueError(f"carry_face_labels: parent must hold face indices, not {parent.dtype}")
    outside = parent[(parent < 0) | (parent >= len(labels))]
    if len(outside):
        raise ValueError(f"carry_face_labels: parent face index {int(outside[0])} outside the "
                         f"source mesh's {len(labels)} faces")
    return np.ascontiguousarray(labels[parent].astype(np.int32, copy=False))


def subdivide_with_parents(V, F):
    """Each triangle into 4 at its edge midpoints (orientation kept): (V2, F2, parent), parent[i]
    the face of F that new face i lies in (the four children of face f are f, f + #F, f + 2 #F,
    f + 3 #F)."""
    V = np.asarray(V, np.float64)
    F = np.asarray(F, np.int64)
    corners = np.stack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], axis=1).reshape(-1, 2)
    unique, inverse = np.unique(np.sort(corners, axis=1), axis=0, return_inverse=True)
    mid = len(V) + inverse.reshape(-1, 3)  # midpoint of (0,1), (1,2), (2,0) of every face
    V2 = np.vstack([V, 0.5 * (V[unique[:, 0]] + V[unique[:, 1]])])
    a, b, c = F[:, 0], F[:, 1], F[:, 2]
    ab, bc, ca = mid[:, 0], mid[:, 1], mid[:, 2]
    F2 = np.vstack([np.column_stack([a, ab, ca]), np.column_stack([ab, b, bc]),
                    np.column_stack([ca, bc, c]), np.column_stack([ab, bc, ca])])
    return (np.ascontiguousarray(V2), np.ascontiguousarray(F2, np.int32),
            np.tile(np.arange(len(F)), 4))


def derived_mesh_samples(V, F, parent, face_labelings, max_rows=None, seed=0, X=None, **options):
    """Training rows of a derived mesh whose faces came from a labelled source mesh: (X, p) with
    the features of the derived mesh (X computed with `options` unless given, one row per
    edge of mesh_edges order) and p(e) from the source's human labelings carried by `parent`
    (carry_face_labels). max_rows: keep a seeded random subset of at most that many edges (so a
    4x mesh weighs no more than its source in training; None keeps all)."""
    from ._arrays import as_faces, as_vertices

    V, F = as_vertices(V), as_faces(F)
    if len(parent) != len(F):
        raise ValueError(f"derived_mesh_samples: {len(parent)} parents for {len(F)} faces")
    carried = [carry_face_labels(l, parent) for l in face_labelings]
    p = _native.edge_boundary_probability(V, F, carried)
    if X is None:
        X = edge_features(V, F, **options).features
    if len(X) != len(p):
        raise ValueError(f"derived_mesh_samples: {len(X)} feature rows for {len(p)} edges")
    if max_rows is not None and len(p) > max_rows:
        keep = np.sort(np.random.default_rng(seed).choice(len(p), int(max_rows), replace=False))
        X, p = X[keep], p[keep]
    return np.ascontiguousarray(X), np.ascontiguousarray(p)


# ---- Princeton-layout data -----------------------------------------------------------------

@dataclass
class LabelledMesh:
    model_id: int
    mesh_path: str
    seg_paths: list


def princeton_models(data_dir, ids=None):
    """The models of a Princeton-layout directory (off/N.off, seg/Benchmark/N/N_k.seg), sorted
    by id; `ids` restricts them. ValueError when the layout is wrong or an id is missing."""
    off_dir = os.path.join(data_dir, "off")
    seg_dir = os.path.join(data_dir, "seg", "Benchmark")
    if not os.path.isdir(off_dir) or not os.path.isdir(seg_dir):
        raise ValueError(f"{data_dir}: not a Princeton-layout directory (needs off/ and seg/Benchmark/)")
    available = sorted(int(m.group(1)) for m in
                       (re.fullmatch(r"(\d+)\.off", n) for n in os.listdir(off_dir)) if m)
    if ids is None:
        ids = available
    missing = sorted(set(ids) - set(available))
    if missing:
        raise ValueError(f"{data_dir}: no off/N.off for ids {missing}")

    def natural(path):
        return int(re.search(r"_(\d+)\.seg$", path).group(1)) if re.search(r"_(\d+)\.seg$", path) else 0

    out = []
    for i in sorted(ids):
        segs = sorted(glob.glob(os.path.join(seg_dir, str(i), f"{i}_*.seg")), key=natural)
        if not segs:
            raise ValueError(f"{data_dir}: model {i} has no segmentations in seg/Benchmark/{i}/")
        out.append(LabelledMesh(i, os.path.join(off_dir, f"{i}.off"), segs))
    return out


def parse_ids(text):
    """'1-6,21,23-24' -> [1, 2, 3, 4, 5, 6, 21, 23, 24]."""
    ids = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        if "-" in part:
            a, b = part.split("-", 1)
            ids.extend(range(int(a), int(b) + 1))
        else:
            ids.append(int(part))
    return sorted(set(ids))


# ---- per-mesh features, cached on disk -----------------------------------------------------

# Feature options added after the thesis features: left out of the cache key at their default
# (0, the thesis features), so caches made before they existed stay valid.
_SURFACE_OPTIONS = ("curvature_smoothing_radius", "edge_radius")


def _cache_key(mesh_path, options):
    options = {k: v for k, v in options.items() if not (k in _SURFACE_OPTIONS and v == 0)}
    digest = hashlib.sha1()
    with open(mesh_path, "rb") as f:
        digest.update(f.read())
    digest.update(json.dumps(dict(sorted(options.items())), sort_keys=True).encode())
    digest.update(str(_native.FEATURE_VERSION).encode())
    return digest.hexdigest()


def cached_mesh_features(mesh_path, cache_dir=None, **options):
    """(mesh, EdgeFeatureResult-like dict with 'edges', 'features') for a mesh file, read from
    the cache when the file, the options and the feature code are unchanged."""
    cache_dir = cache_dir or default_cache_dir()
    all_options = dict(feature_option_defaults(), **options)
    key = _cache_key(mesh_path, all_options)
    cache_path = os.path.join(cache_dir, f"{key}.npz")
    mesh = load_mesh(mesh_path)
    if os.path.exists(cache_path):
        try:
            with np.load(cache_path) as data:
                return mesh, data["edges"], data["features"], True
        except (OSError, ValueError, KeyError):
            pass  # a damaged cache entry is recomputed
    result = edge_features(mesh.V, mesh.F, **options)
    os.makedirs(cache_dir, exist_ok=True)
    tmp = cache_path + f".{os.getpid()}.tmp.npz"
    np.savez(tmp, edges=result.edges, features=result.features)
    os.replace(tmp, cache_path)
    return mesh, result.edges, result.features, False


def training_set(models, cache_dir=None, progress=True, **options):
    """Stacked features X, targets p and per-mesh row ranges of the given LabelledMesh list."""
    Xs, ps, ranges, fresh_seconds, cached = [], [], [], 0.0, 0
    start_row = 0
    bar = ProgressBar(len(models), "features") if progress else None
    if bar:
        bar.__enter__()
    try:
        for m in models:
            t = time.perf_counter()
            mesh, edges, X, from_cache = cached_mesh_features(m.mesh_path, cache_dir, **options)
            if from_cache:
                cached += 1
            else:
                fresh_seconds += time.perf_counter() - t
            labelings = [read_labels(s, mesh.num_faces) for s in m.seg_paths]
            p = _native.edge_boundary_probability(mesh.V, mesh.F, labelings)
            Xs.append(X)
            ps.append(p)
            ranges.append((start_row, start_row + len(X)))
            start_row += len(X)
            if bar:
                bar.advance(f"model {m.model_id}")
    finally:
        if bar:
            bar.__exit__(None, None, None)
    return np.vstack(Xs), np.concatenate(ps), ranges, {"feature_seconds_fresh": fresh_seconds,
                                                        "meshes_from_cache": cached}


def train(data_dir, ids=None, rounds=None, cache_dir=None, progress=True, **feature_options):
    """Train the boundary-edge function on a Princeton-layout directory; returns BoundaryModel.
    feature_options: other feature parameters than the defaults (an experiment: the model
    records them, and load_model refuses it to callers that compute the default features)."""
    models = princeton_models(data_dir, ids)
    X, p, _, stats = training_set(models, cache_dir, progress, **feature_options)
    options = dict(_native.adaboost_option_defaults())
    if rounds is not None:
        options["rounds"] = int(rounds)
    t = time.perf_counter()
    trained = _native.train_adaboost(X, p, options)
    boost_seconds = time.perf_counter() - t
    training = {
        "data": os.path.abspath(data_dir),
        "ids": [m.model_id for m in models],
        "num_meshes": len(models),
        "num_edges": int(len(X)),
        "num_segmentations": int(sum(len(m.seg_paths) for m in models)),
        "adaboost_options": options,
        "feature_options": dict(feature_option_defaults(), **feature_options),
        "feature_version": int(_native.FEATURE_VERSION),
        "final_training_error": float(trained["training_error"][-1]),
        "seconds": {"features_fresh": round(stats["feature_seconds_fresh"], 3),
                    "boosting": round(boost_seconds, 3)},
    }
    return BoundaryModel(trained["feature"], trained["threshold"], trained["polarity"],
                         trained["alpha"], edge_feature_names(), training)


def classify(mesh_path, model=None):
    """(mesh, edges, H) for a mesh file with the given model (path, BoundaryModel or None for the
    shipped default), on features computed with the model's feature parameters."""
    if not isinstance(model, BoundaryModel):
        model = load_model(model)
    mesh = load_mesh(mesh_path)
    result = edge_features(mesh.V, mesh.F, **model.feature_options)
    return mesh, result.edges, model.evaluate(result.features)
