#!/usr/bin/python3
"""Whether a change leaves the segmentations of every shared Princeton model identical.

Dumps face labels, vertex labels, boundary loops, warnings and the level kept for every model
of ../shared/data/princeton-seg (shipped default model) under several option sets, and compares
two dumps exactly (for pure speed-ups and refactorings of the segmentation pipeline).

H is computed once per model and cached in the dump folder (the features are not what a
segmentation speed-up changes), so a second dump runs the pipeline alone.

Usage: bench/check_segmentation_identity.py dump DIR [--ids 1-6] [--h-cache DIR]
       bench/check_segmentation_identity.py compare DIR_BEFORE DIR_AFTER"""

import argparse
import os
import pickle
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))

import meshseg  # noqa: E402
from meshseg.learning import parse_ids, princeton_models  # noqa: E402
from meshseg.model import load_model  # noqa: E402
from meshseg.segmentation import Segmenter, segmentation_option_defaults  # noqa: E402

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "princeton-seg")

# The default options; one level at each of 0, 0.05, ..., 0.45 (computed as the first dumps
# computed them, threshold + k 0.05, so that their names and values stay comparable); the
# thesis pipeline; and the convex loops kept (as the skeleton's segmentation does).
_DEFAULTS = segmentation_option_defaults()
_STEP = 0.05
OPTION_SETS = {"default": {}}
OPTION_SETS.update({f"levels1_t{t:.2f}": {"levels": 1, "threshold": t}
                    for t in (_DEFAULTS["threshold"] + k * _STEP for k in range(10))})
OPTION_SETS["thesis"] = {"thesis_pipeline": True}
OPTION_SETS["keep_convex"] = {"keep_convex_loops": True}


def model_h(model_info, mesh, model, cache_dir):
    path = os.path.join(cache_dir, f"H_{model_info.model_id}.npy")
    if os.path.exists(path):
        return np.load(path)
    H = Segmenter(mesh.V, mesh.F, model=model).H
    np.save(path, H)
    return H


def dump(args):
    os.makedirs(args.dir, exist_ok=True)
    cache = args.h_cache or args.dir
    os.makedirs(cache, exist_ok=True)
    model = load_model()
    for info in princeton_models(DATA, parse_ids(args.ids) if args.ids else None):
        mesh = meshseg.load_mesh(info.mesh_path)
        segmenter = Segmenter(mesh.V, mesh.F, H=model_h(info, mesh, model, cache))
        results = {}
        for name, options in OPTION_SETS.items():
            r = segmenter.segment(**options)
            results[name] = dict(face_labels=np.asarray(r.face_labels),
                                 vertex_labels=np.asarray(r.vertex_labels),
                                 num_segments=r.num_segments,
                                 boundary_loops=[np.asarray(l).tolist() for l in r.boundary_loops],
                                 warnings=list(r.warnings), num_regions=r.num_regions,
                                 threshold=r.threshold, boundary_evidence=r.boundary_evidence)
        with open(os.path.join(args.dir, f"seg_{info.model_id}.pkl"), "wb") as out:
            pickle.dump(results, out)
        print(info.model_id, {k: v["num_segments"] for k, v in results.items()}, flush=True)
    return 0


def compare(args):
    names = sorted(f for f in os.listdir(args.before) if f.startswith("seg_"))
    differences = 0
    compared = set()
    for name in names:
        after_path = os.path.join(args.after, name)
        if not os.path.exists(after_path):
            print(f"{name}: missing after")
            differences += 1
            continue
        with open(os.path.join(args.before, name), "rb") as f:
            before = pickle.load(f)
        with open(after_path, "rb") as f:
            after = pickle.load(f)
        for options, b in before.items():
            if options not in after:
                print(f"{name} {options}: missing after")
                differences += 1
                continue
            compared.add(options)
            a = after[options]
            for key, value in b.items():
                other = a[key]
                same = (np.array_equal(value, other) if isinstance(value, np.ndarray)
                        else value == other)
                if not same:
                    differences += 1
                    print(f"{name} {options}: {key} differs")
    print(f"{len(names)} models x {len(compared)} option sets compared "
          f"({', '.join(sorted(compared))}): {differences} differences")
    return 1 if differences else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    d = sub.add_parser("dump")
    d.add_argument("dir")
    d.add_argument("--ids")
    d.add_argument("--h-cache", help="folder of cached H (default: the dump folder)")
    c = sub.add_parser("compare")
    c.add_argument("before")
    c.add_argument("after")
    args = parser.parse_args()
    return dump(args) if args.command == "dump" else compare(args)


if __name__ == "__main__":
    sys.exit(main())
