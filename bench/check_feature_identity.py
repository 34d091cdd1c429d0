#!/usr/bin/python3
"""Whether a change leaves H identical: static H of the shared Princeton models and per-frame H
of shared animations, dumped and compared exactly (for speed-ups of the feature stages and of
the per-frame path; identical H means identical segmentations and skeletons).

Usage: bench/check_feature_identity.py dump DIR [--ids 1-6] [--sequences crane,pdance]
       bench/check_feature_identity.py compare DIR_BEFORE DIR_AFTER
Time the per-frame path alone with `bench/check_feature_identity.py dump DIR --ids 1`: it prints
wall and process CPU seconds per sequence."""

import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))

from meshseg import _native  # noqa: E402
from meshseg.animation_io import load_sequence  # noqa: E402
from meshseg.features import edge_features  # noqa: E402
from meshseg.learning import parse_ids, princeton_models  # noqa: E402
from meshseg.mesh import load_mesh  # noqa: E402
from meshseg.model import load_model  # noqa: E402

SHARED = os.path.join(os.path.dirname(ROOT), "shared", "data")


def dump(args):
    os.makedirs(args.dir, exist_ok=True)
    model = load_model()
    start = time.perf_counter()
    ids = parse_ids(args.ids) if args.ids else None
    for info in princeton_models(os.path.join(SHARED, "princeton-seg"), ids):
        mesh = load_mesh(info.mesh_path)
        features = edge_features(mesh.V, mesh.F)
        np.save(os.path.join(args.dir, f"H_{info.model_id}.npy"), model.evaluate(features.features))
    print(f"static H: {time.perf_counter() - start:.1f} s", flush=True)
    for name in filter(None, args.sequences.split(",")):
        folder = os.path.join(SHARED, "animations", name)
        F, frames = load_sequence(os.path.join(folder, f"{name}.obj"),
                                  os.path.join(folder, f"{name}.pc2"))
        V = frames[0]
        reference = edge_features(V, F)
        wall, cpu = time.perf_counter(), time.process_time()
        H, _, _ = _native.frame_boundary_functions(
            V, F, reference.vertex_criteria, np.ascontiguousarray(frames.reshape(len(frames), -1)[1:]),
            model.feature, model.threshold, model.polarity, model.alpha, len(model.feature_names))
        print(f"{name}: {len(frames) - 1} frames of {frames.shape[1]} vertices, "
              f"{time.perf_counter() - wall:.2f} s wall, {time.process_time() - cpu:.2f} s CPU",
              flush=True)
        np.save(os.path.join(args.dir, f"frames_{name}.npy"), H)
    return 0


def compare(args):
    names = sorted(f for f in os.listdir(args.before) if f.endswith(".npy"))
    worst, differing, missing = 0.0, [], []
    for name in names:
        path = os.path.join(args.after, name)
        if not os.path.exists(path):
            missing.append(name)
            continue
        a, b = np.load(os.path.join(args.before, name)), np.load(path)
        d = float(np.abs(a - b).max()) if a.shape == b.shape else float("inf")
        if d > 0:
            differing.append((name, d))
        worst = max(worst, d)
    print(f"{len(names) - len(missing)} arrays compared, max |dH| = {worst:g}")
    for name, d in differing:
        print(f"  {name}: max |dH| = {d:g}")
    if missing:
        print(f"  missing after: {', '.join(missing)}")
    return 1 if differing or missing else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    d = sub.add_parser("dump")
    d.add_argument("dir")
    d.add_argument("--ids", help="Princeton model ids (default: all)")
    d.add_argument("--sequences", default="crane,pdance",
                   help="shared animations whose per-frame H is dumped (default crane,pdance)")
    c = sub.add_parser("compare")
    c.add_argument("before")
    c.add_argument("after")
    args = parser.parse_args()
    return dump(args) if args.command == "dump" else compare(args)


if __name__ == "__main__":
    sys.exit(main())
