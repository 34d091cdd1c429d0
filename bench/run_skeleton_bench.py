#!/usr/bin/python3
"""Speed of extract_skeleton end to end, per stage, on horse-collapse (48 frames) and pdance.

Median wall-clock seconds per stage over a few runs, on horse-collapse's first 48 frames (8431
vertices; goal <= 10 s) and pdance (7061 vertices, 201 frames; goal <= 30 s). Reading the
cache is included in "total".

    /usr/bin/python3 bench/run_skeleton_bench.py [--runs 3] [--step 1] [--only crane-x4]

crane-x4 stands in for elephant-gallop (42k vertices, 48 frames; issue 15 goal <= 4 s), which
the shared data do not have: crane's first 48 frames, every frame subdivided once (each
triangle into 4 at its edge midpoints), 40,002 vertices. "cpu" is the process's CPU time
(all threads), which the other load on a shared machine inflates less than the wall clock.

Stages: reference_features (full features and H of the reference frame), frame_features (H
of the other frames, in parallel in C++), segmentation (the pipeline once, on the reference
frame), merge, skeleton, rig.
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
CASES = [("horse-collapse", 48, 10.0), ("pdance", None, 30.0), ("crane-x4", 48, 4.0)]


def subdivided(F, frames):
    """Every frame subdivided once (scaling bench's midpoint subdivision, same numbering)."""
    sys.path.insert(0, HERE)
    from run_scaling_bench import subdivide

    out = None
    for k in range(len(frames)):
        V2, F2 = subdivide(frames[k], F)
        if out is None:
            out = np.empty((len(frames),) + V2.shape)
        out[k] = V2
    return F2, out


def load_case(name, num_frames):
    source = name[:-3] if name.endswith("-x4") else name
    F, frames = load_sequence(os.path.join(DATA, source, f"{source}.obj"),
                              os.path.join(DATA, source, f"{source}.pc2"))
    if num_frames:
        frames = frames[:num_frames]
    if name.endswith("-x4"):
        F, frames = subdivided(F, frames)
    return F, frames


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--step", type=int, default=1)
    parser.add_argument("--only", nargs="*", help="cases to run (default: all)")
    args = parser.parse_args(argv)
    if not os.path.isdir(DATA):
        print(f"no shared data at {DATA}")
        return 0
    print(f"{os.cpu_count()} cores; medians of {args.runs} runs, step {args.step}")
    for name, num_frames, goal in CASES:
        if args.only and name not in args.only:
            continue
        times = []
        for _ in range(args.runs):
            start = time.perf_counter()
            F, frames = load_case(name, num_frames)
            read = time.perf_counter() - start  # subdivision included for crane-x4
            start_rig, cpu = time.perf_counter(), time.process_time()
            result = extract_skeleton(F, frames, step=args.step)
            seconds = dict(read=read, **result.seconds,
                           skeleton_total=time.perf_counter() - start_rig,
                           cpu=time.process_time() - cpu, total=time.perf_counter() - start)
            times.append(seconds)
        stages = list(times[0])
        medians = {s: float(np.median([t[s] for t in times])) for s in stages}
        line = " ".join(f"{s} {medians[s]:.3f}" for s in stages if s != "total")
        print(f"{name} ({frames.shape[1]} vertices, {frames.shape[0]} frames): total "
              f"{medians['total']:.2f} s (goal {goal:.0f} s) | {line}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
