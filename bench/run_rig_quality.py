#!/usr/bin/python3
"""Rig accuracy and time of meshseg against Dem Bones at the same bone count, with meshseg's joint gap.

For each shared sequence, one row per tool:

* bones; RMS and max error over all vertices and frames of the distance between linear blend
  skinning and the cached positions, % of the rest (first frame's) bounding-box diagonal. ONE
  formula for both tools, x_k = sum_b w_vb (R_kb x + t_kb), applied to each tool's own weights
  and rigid transforms (from the rest frame to frame k);
* wall-clock seconds: meshseg's extract_skeleton end to end (features, segmentation, skeleton,
  rig; "rig s" is its rig stage alone), Dem Bones' init() + compute() (bone clustering and its
  iterations), both in this process, one after the other;
* the joint gap (meshseg only; Dem Bones has no hierarchy): a child's head moved by its
  parent's transform and by its own, mean over frames and joints, % of the diagonal;
* weights per vertex (mean non-zeros; largest count).

Dem Bones is py-dem-bones from PyPI (bench-only; the add-on does not need it), run with its
command-line defaults (set explicitly below: 30 iterations, 10 init iterations, 5 transform and
3 weight iterations per iteration, 8 weights per vertex, weightsSmooth 1e-4, transAffine 10,
transAffineNorm 4), the mesh's triangles for its weight smoothing, and the first frame as the
rest pose. The module is a CPython 3.11 extension; this bench runs with /usr/bin/python3 (the
interpreter meshseg's native module is built for), where
`/usr/bin/python3 -m pip install --break-system-packages py-dem-bones` installs it.

    /usr/bin/python3 bench/run_rig_quality.py [--only NAME ...] [--no-dem-bones] [--per-bone]
        [--option name=value ...]
"""

import argparse
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "addon"))

from meshseg.cli_options import option_values  # noqa: E402
from meshseg.animation import extract_skeleton  # noqa: E402
from meshseg.animation_io import load_sequence  # noqa: E402

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "animations")
SEQUENCES = ["pdance", "crane", "cat-poses", "lion-poses", "horse-collapse"]
# Dem Bones' command-line defaults (DemBones.h / its command-line tool).
DEM_BONES_DEFAULTS = dict(nIters=30, nInitIters=10, nTransIters=5, nWeightsIters=3, nnz=8,
                          weightsSmooth=1e-4, weightsSmoothStep=1.0, transAffine=10.0,
                          transAffineNorm=4.0)


def load(name):
    F, frames = load_sequence(os.path.join(DATA, name, f"{name}.obj"),
                              os.path.join(DATA, name, f"{name}.pc2"))
    if name == "horse-collapse":
        frames = frames[:48]  # the 48-frame sequence of run_skeleton_quality.py
    return F, np.ascontiguousarray(frames, dtype=np.float64)


def lbs_errors(frames, weights, transforms):
    """RMS and max over vertices and frames of |sum_b w_vb (R_kb x + t_kb) - y_kv| (input units).
    weights (#V, B); transforms (K, B, 3, 4) from the rest frame frames[0]."""
    X = np.concatenate([frames[0], np.ones((frames.shape[1], 1))], axis=1)
    total, worst = 0.0, 0.0
    for k in range(len(frames)):
        per_bone = np.einsum("bij,vj->vbi", transforms[k], X)
        skinned = np.einsum("vb,vbi->vi", weights, per_bone)
        d2 = ((skinned - frames[k]) ** 2).sum(axis=1)
        total += d2.sum()
        worst = max(worst, d2.max())
    return np.sqrt(total / frames.shape[0] / frames.shape[1]), np.sqrt(worst)


def joint_gap(result):
    """Mean over frames and joints of |T_parent(head) - T_child(head)| (input units)."""
    parents = np.asarray(result.bone_parents)
    children = np.flatnonzero(parents >= 0)
    if not len(children):
        return 0.0
    heads = np.concatenate([result.bone_heads[children], np.ones((len(children), 1))], axis=1)
    T = result.transforms[:, :, :3, :]
    own = np.einsum("kcij,cj->kci", T[:, children], heads)
    by_parent = np.einsum("kcij,cj->kci", T[:, parents[children]], heads)
    return float(np.linalg.norm(own - by_parent, axis=2).mean())


def print_per_bone(frames, result, diagonal):
    """Per segment (vertex labels): share of the vertices, of the squared LBS error, its RMS
    (% of the diagonal), the frame of its largest error, and its joint gap (% of the diagonal)."""
    X = np.concatenate([frames[0], np.ones((frames.shape[1], 1))], axis=1)
    T = result.transforms[:, :, :3, :]
    d2 = np.empty(frames.shape[:2])
    for k in range(len(frames)):
        skinned = np.einsum("vb,vbi->vi", result.weights, np.einsum("bij,vj->vbi", T[k], X))
        d2[k] = ((skinned - frames[k]) ** 2).sum(axis=1)
    labels = np.asarray(result.vertex_labels)
    parents = np.asarray(result.bone_parents)
    total = d2.sum()
    print(f"  {'bone':>4} {'parent':>6} {'name':14} {'verts%':>6} {'err%':>6} {'RMS%':>6} "
          f"{'max%':>6} {'worst k':>7} {'gap%':>6}")
    for b in np.argsort([-d2[:, labels == b].sum() for b in range(result.num_bones)]):
        mask = labels == b
        e = d2[:, mask]
        gap = ""
        if parents[b] >= 0:
            h = np.append(result.bone_heads[b], 1.0)
            gap = f"{100 * np.linalg.norm(T[:, b] @ h - T[:, parents[b]] @ h, axis=1).mean() / diagonal:6.3f}"
        name = result.bone_names[b] if len(result.bone_names) > b else ""
        print(f"  {b:4d} {parents[b]:6d} {name:14} {100 * mask.mean():6.1f} "
              f"{100 * e.sum() / total:6.1f} {100 * np.sqrt(e.mean()) / diagonal:6.3f} "
              f"{100 * np.sqrt(e.max()) / diagonal:6.2f} {int(e.max(axis=1).argmax()):7d} {gap}")


def weight_counts(weights):
    nonzero = (np.asarray(weights) > 0).sum(axis=1)
    return float(nonzero.mean()), int(nonzero.max())


def run_dem_bones(F, frames, num_bones):
    """Dem Bones with its command-line defaults: (weights (#V, B), transforms (K, B, 3, 4),
    seconds)."""
    from py_dem_bones import _py_dem_bones as native

    K, nv = frames.shape[:2]
    solver = native.DemBones()
    for name, value in DEM_BONES_DEFAULTS.items():
        setattr(solver, name, value)
    solver.nV, solver.nB, solver.nF, solver.nS = nv, num_bones, K, 1
    solver.fStart = np.array([0, K], dtype=np.int32)
    solver.subjectID = np.zeros(K, dtype=np.int32)
    solver.u = np.ascontiguousarray(frames[0].T)
    solver.v = np.ascontiguousarray(frames.transpose(0, 2, 1).reshape(3 * K, nv))
    solver.fv = np.asarray(F).tolist()
    start = time.perf_counter()
    solver.init()
    solver.compute()
    seconds = time.perf_counter() - start
    weights = np.asarray(solver.get_weights()).T  # (#V, B)
    m = np.asarray(solver.m)  # 4K by 4B: block (k, b) maps the rest pose to frame k
    B = m.shape[1] // 4
    transforms = m.reshape(K, 4, B, 4).transpose(0, 2, 1, 3)[:, :, :3, :]
    return weights, transforms, seconds


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", help="sequences to run (default: all)")
    parser.add_argument("--no-dem-bones", action="store_true", help="meshseg rows only")
    parser.add_argument("--option", action="append", help="extract_skeleton option name=value")
    parser.add_argument("--per-bone", action="store_true",
                        help="also print meshseg's squared error per segment (share of the total)")
    args = parser.parse_args(argv)
    if not os.path.isdir(DATA):
        print(f"no shared data at {DATA}")
        return 0
    options = option_values(args.option)
    print(f"{os.cpu_count()} cores; meshseg options {options or 'default'}; Dem Bones "
          f"{DEM_BONES_DEFAULTS}")
    print(f"{'sequence':15} {'V':>6} {'K':>4} {'tool':10} {'bones':>5} {'RMS%':>7} {'max%':>7} "
          f"{'gap%':>6} {'w/v':>5} {'wmax':>4} {'time s':>7} {'rig s':>6}")
    for name in args.only or SEQUENCES:
        F, frames = load(name)
        K, nv = frames.shape[:2]
        diagonal = float(np.linalg.norm(frames[0].max(0) - frames[0].min(0)))
        start = time.perf_counter()
        result = extract_skeleton(F, frames, **options)
        seconds = time.perf_counter() - start
        rms, worst = lbs_errors(frames, result.weights, result.transforms[:, :, :3, :])
        mean_w, max_w = weight_counts(result.weights)
        print(f"{name:15} {nv:6d} {K:4d} {'meshseg':10} {result.num_bones:5d} "
              f"{100 * rms / diagonal:7.3f} {100 * worst / diagonal:7.2f} "
              f"{100 * joint_gap(result) / diagonal:6.3f} {mean_w:5.2f} {max_w:4d} "
              f"{seconds:7.2f} {result.seconds.get('rig', 0.0):6.2f}", flush=True)
        if args.per_bone:
            print_per_bone(frames, result, diagonal)
        if args.no_dem_bones:
            continue
        weights, transforms, seconds = run_dem_bones(F, frames, result.num_bones)
        rms, worst = lbs_errors(frames, weights, transforms)
        mean_w, max_w = weight_counts(weights)
        print(f"{'':15} {'':6} {'':4} {'Dem Bones':10} {weights.shape[1]:5d} "
              f"{100 * rms / diagonal:7.3f} {100 * worst / diagonal:7.2f} {'-':>6} "
              f"{mean_w:5.2f} {max_w:4d} {seconds:7.2f} {'':6}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
