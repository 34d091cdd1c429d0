#!/usr/bin/python3
"""Speed of segmentation: features, H and every pipeline stage, per Princeton model and 284.off.

Features, H and every pipeline stage per model of ../shared/data/princeton-seg (features
computed fresh, no cache), median over the models, and the 25k-vertex armadillo 284 on its own
(median of --repeats runs).

Usage: bench/run_segmentation_bench.py [--ids 1-6,21-26] [--repeats 3]"""

import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))

import meshseg  # noqa: E402
from meshseg.learning import parse_ids, princeton_models  # noqa: E402
from meshseg.model import load_model  # noqa: E402
from meshseg.segmentation import Segmenter  # noqa: E402

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "princeton-seg")


def timed_segmentation(path, model):
    mesh = meshseg.load_mesh(path)
    start = time.perf_counter()
    result = Segmenter(mesh.V, mesh.F, model=model).segment()
    total = time.perf_counter() - start
    return len(mesh.V), total, result.seconds, result.num_segments


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ids")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    if not os.path.isdir(DATA):
        sys.exit(f"no Princeton data at {DATA}")
    model = load_model()
    models = princeton_models(DATA, parse_ids(args.ids) if args.ids else None)
    rows = [timed_segmentation(m.mesh_path, model) for m in models]
    stages = list(rows[0][2])
    print(f"{len(rows)} Princeton models, median vertices {int(np.median([r[0] for r in rows]))}:")
    for stage in stages:
        print(f"  {stage:<18} median {np.median([r[2].get(stage, 0.0) for r in rows]):7.3f} s")
    totals = [r[1] for r in rows]
    print(f"  {'total':<18} median {np.median(totals):7.3f} s   max {np.max(totals):.3f} s"
          f"   (mean segments {np.mean([r[3] for r in rows]):.1f})")
    runs = [timed_segmentation(os.path.join(DATA, "off", "284.off"), model) for _ in range(args.repeats)]
    print(f"284.off ({runs[0][0]} vertices), median of {args.repeats}:")
    for stage in runs[0][2]:
        print(f"  {stage:<18} {np.median([r[2][stage] for r in runs]):7.3f} s")
    print(f"  {'total':<18} {np.median([r[1] for r in runs]):7.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
