#!/usr/bin/python3
"""Speed of training on the shared Princeton models (fresh and cached features), of classifying.

Train on all shared Princeton models with an empty feature cache (features computed fresh),
then again with the cache filled; print the time of features and of boosting, and the median
classification time (features + H) per mesh.

Usage: bench/run_training_bench.py [--rounds T]"""

import argparse
import os
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))

from meshseg.learning import classify, princeton_models, train  # noqa: E402

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "princeton-seg")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int)
    args = parser.parse_args()
    if not os.path.isdir(DATA):
        sys.exit(f"no Princeton data at {DATA}")
    with tempfile.TemporaryDirectory() as cache:
        for label in ("fresh features", "cached features"):
            start = time.perf_counter()
            model = train(DATA, rounds=args.rounds, cache_dir=cache, progress=False)
            total = time.perf_counter() - start
            t = model.training
            print(f"{label}: {t['num_meshes']} meshes, {t['num_edges']} edges, {model.rounds} rounds: "
                  f"total {total:.1f} s, features {t['seconds']['features_fresh']:.1f} s, "
                  f"boosting {t['seconds']['boosting']:.1f} s")
    seconds = []
    for m in princeton_models(DATA):
        start = time.perf_counter()
        classify(m.mesh_path, model)
        seconds.append(time.perf_counter() - start)
    print(f"classification (load, features, H) per mesh: median {np.median(seconds):.3f} s, "
          f"max {np.max(seconds):.3f} s over {len(seconds)} meshes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
