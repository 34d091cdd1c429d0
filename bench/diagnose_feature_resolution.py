#!/usr/bin/python3
"""Which edge features move with the resolution: each feature on the edges of a subdivided
(sub4) or remeshed (remesh1, remesh4) mesh against the same feature on the original edge
nearest to it (midpoint to midpoint, among the 3 edges of the original face the new edge's face
lies on), scale-free: Spearman rank correlation, and the shift of
the median and the ratio of the interquartile ranges, both over the original's spread.

A diagnostic (issue 15 item 2): run it on chosen-on models only (not bench/internal_test_models.txt).

Usage: bench/diagnose_feature_resolution.py --models 1,21,... [--feature-option NAME=VALUE ...]
    [--variants sub4,remesh4] [--work /tmp/resquality/meshes]
"""

import argparse
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.join(ROOT, "bench"))

from meshseg import _native  # noqa: E402
from meshseg.cli_options import option_values  # noqa: E402
from meshseg.features import edge_features  # noqa: E402
from meshseg.learning import subdivide_with_parents  # noqa: E402
from meshseg.mesh import load_mesh  # noqa: E402
from run_learning_cv import internal_test_ids  # noqa: E402
from run_resolution_quality import DATA, remesh  # noqa: E402


def midpoints(V, E):
    return 0.5 * (V[E[:, 0]] + V[E[:, 1]])


def edge_index(E, n):
    """Sorted (a, b) pairs -> row in E, as a dict over a * n + b."""
    E = np.sort(np.asarray(E, np.int64), axis=1)
    return dict(zip((E[:, 0] * n + E[:, 1]).tolist(), range(len(E))))


def face_edges(F, index, n):
    """#F by 3 edge rows of each face's edges (01, 12, 20)."""
    F = np.asarray(F, np.int64)
    out = np.empty((len(F), 3), np.int64)
    for j in range(3):
        a, b = F[:, j], F[:, (j + 1) % 3]
        keys = np.minimum(a, b) * n + np.maximum(a, b)
        out[:, j] = [index[k] for k in keys.tolist()]
    return out


def nearest_parent_edge(V, E, F, V2, E2, F2, parent):
    """For each edge of the new mesh, the original edge nearest to it (midpoints) among the
    edges of the original face its first face lies on."""
    fe = face_edges(F, edge_index(E, len(V)), len(V))
    fe2 = face_edges(F2, edge_index(E2, len(V2)), len(V2))
    first_face = np.full(len(E2), -1, np.int64)
    for j in range(3):
        first_face[fe2[::-1, j]] = np.arange(len(F2))[::-1]
    candidates = fe[np.asarray(parent)[first_face]]  # #E2 by 3 original edges
    m2 = midpoints(V2, np.asarray(E2))
    m = midpoints(V, np.asarray(E))
    d = np.linalg.norm(m[candidates] - m2[:, None, :], axis=2)
    return candidates[np.arange(len(E2)), d.argmin(axis=1)]


def spearman(x, y):
    rx, ry = np.argsort(np.argsort(x)), np.argsort(np.argsort(y))
    return float(np.corrcoef(rx, ry)[0, 1])


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--models", default="1,21,41,61,81,101,181,201,281,381")
    parser.add_argument("--variants", default="sub4,remesh1,remesh4")
    parser.add_argument("--feature-option", action="append", default=[])
    parser.add_argument("--work", default="/tmp/resquality/meshes")
    parser.add_argument("--remesh-tool", default=os.path.join(ROOT, "build", "bench", "bench_cgal_remesh"))
    args = parser.parse_args()
    options = option_values(args.feature_option)
    ids = [int(i) for i in args.models.split(",")]
    if set(ids) & internal_test_ids():
        parser.error("--models: the untouched models of bench/internal_test_models.txt are not for diagnosis")
    variants = args.variants.split(",")
    names = _native.edge_feature_names()
    stats = {v: [] for v in variants}  # per model: (#features by 3) rho, shift, spread ratio
    for i in ids:
        path = os.path.join(DATA, "off", f"{i}.off")
        mesh = load_mesh(path)
        V, F = np.ascontiguousarray(mesh.V, np.float64), np.ascontiguousarray(mesh.F, np.int32)
        base = edge_features(V, F, **options)
        X0 = base.features
        q25, q50, q75 = np.percentile(X0, [25, 50, 75], axis=0)
        spread = np.maximum(q75 - q25, 1e-12)
        for v in variants:
            if v == "sub4":
                V2, F2, parent = subdivide_with_parents(V, F)
            else:
                V2, F2, parent = remesh(args.remesh_tool, path, int(v[len("remesh"):]), args.work)
            V2, F2 = np.ascontiguousarray(V2, np.float64), np.ascontiguousarray(F2, np.int32)
            r = edge_features(V2, F2, **options)
            nearest = nearest_parent_edge(V, base.edges, F, V2, r.edges, F2, parent)
            X1, Xp = r.features, X0[nearest]
            rows = []
            for k in range(X0.shape[1]):
                rho = spearman(X1[:, k], Xp[:, k]) if np.ptp(X1[:, k]) > 0 else np.nan
                p25, p50, p75 = np.percentile(X1[:, k], [25, 50, 75])
                rows.append((rho, (p50 - q50[k]) / spread[k], (p75 - p25) / spread[k]))
            stats[v].append(np.array(rows))
        print(f"model {i} done", file=sys.stderr, flush=True)
    print(f"feature options {options or 'thesis defaults'}; models {args.models}")
    print(f"{'feature':<28}" + "".join(f"{v + ' rho':>13}{'shift':>7}{'iqr':>6}" for v in variants))
    mean = {v: np.nanmean(np.stack(stats[v]), axis=0) for v in variants}
    for k, name in enumerate(names):
        print(f"{name:<28}" + "".join(f"{mean[v][k, 0]:>13.2f}{mean[v][k, 1]:>+7.2f}{mean[v][k, 2]:>6.2f}"
                                      for v in variants))
    print(f"{'mean over features':<28}" + "".join(
        f"{np.nanmean(mean[v][:, 0]):>13.2f}{np.mean(np.abs(mean[v][:, 1])):>7.2f}"
        f"{np.mean(np.abs(np.log(np.maximum(mean[v][:, 2], 1e-6)))):>6.2f}" for v in variants))
    return 0


if __name__ == "__main__":
    sys.exit(main())
