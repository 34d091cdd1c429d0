#!/usr/bin/env python3
"""Speed of extract_skeleton end to end: median wall-clock seconds per stage.

Over a few runs, on horse-collapse's first 48 frames (8431 vertices; goal <= 10 s) and pdance
(7061 vertices, 201 frames; goal <= 30 s). Reading the cache is included in "total".

    /usr/bin/python3 bench/run_skeleton_bench.py [--runs 3] [--step 1]

Stages: reference_features (full features and H of the reference frame), frame_features (H
of the other frames, in parallel in C++), segmentation (the pipeline once, on the reference
frame), merge, split (motion cuts and the second merge), skeleton, rig.
"""

import argparse
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "addon"))

from meshseg.animation import extract_skeleton  # noqa: E402
from meshseg.animation_io import load_sequence  # noqa: E402

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "animations")
CASES = [("horse-collapse", 48, 10.0), ("pdance", None, 30.0)]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--step", type=int, default=1)
    args = parser.parse_args(argv)
    if not os.path.isdir(DATA):
        print(f"no shared data at {DATA}")
        return 0
    print(f"{os.cpu_count()} cores; medians of {args.runs} runs, step {args.step}")
    for name, num_frames, goal in CASES:
        times = []
        for _ in range(args.runs):
            start = time.perf_counter()
            F, frames = load_sequence(os.path.join(DATA, name, f"{name}.obj"),
                                      os.path.join(DATA, name, f"{name}.pc2"))
            if num_frames:
                frames = frames[:num_frames]
            read = time.perf_counter() - start
            result = extract_skeleton(F, frames, step=args.step)
            seconds = dict(read=read, **result.seconds, total=time.perf_counter() - start)
            times.append(seconds)
        stages = list(times[0])
        medians = {s: float(np.median([t[s] for t in times])) for s in stages}
        line = " ".join(f"{s} {medians[s]:.3f}" for s in stages if s != "total")
        print(f"{name} ({frames.shape[1]} vertices, {frames.shape[0]} frames): total "
              f"{medians['total']:.2f} s (goal {goal:.0f} s) | {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
