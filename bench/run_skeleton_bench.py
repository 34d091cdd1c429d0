#!/usr/bin/python3
"""Speed of extract_skeleton end to end, per stage, on horse-collapse (48 frames) and pdance.

Median wall-clock seconds per stage over a few runs, on horse-collapse's first 48 frames (8431
vertices; goal <= 10 s) and pdance (7061 vertices, 201 frames; goal <= 30 s). Reading the
cache is included in "total".

    /usr/bin/python3 bench/run_skeleton_bench.py [--runs 3] [--step 1] [--only crane-x4]

crane-x4 stands in for elephant-gallop (42k vertices, 48 frames; issue 15 goal <= 4 s), which
the shared data do not have: crane's first 48 frames, every frame subdivided once (each
triangle into 4 at its edge midpoints), 40,002 vertices, written once (untimed) as an OBJ and a
PC2 cache to a temporary folder, so that "read" is the reading of such files as it would be for
elephant-gallop, not the subdivision. "cpu" is the process's CPU time (all threads), which the
other load on a shared machine inflates less than the wall clock.

Stages: reference_features (full features and H of the reference frame), frame_features (H
of the other frames, in parallel in C++), segmentation (the pipeline once, on the reference
frame), merge, skeleton, rig.
"""

import argparse
import os
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "addon"))

from meshseg.animation import extract_skeleton  # noqa: E402
from meshseg.animation_io import load_sequence, write_pc2  # noqa: E402

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "animations")
CASES = [("horse-collapse", 48, 10.0), ("pdance", None, 30.0), ("crane-x4", 48, 4.0)]


def subdivided(F, frames):
    """Every frame subdivided once (scaling bench's midpoint subdivision, same numbering)."""
    sys.path.insert(0, HERE)
    from run_scaling_bench import subdivide

    F2 = subdivide(frames[0], F)[1]
    corners = np.stack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], axis=1).reshape(-1, 2)
    unique = np.unique(np.sort(corners, axis=1), axis=0)  # subdivide()'s midpoint order
    mid = 0.5 * (frames[:, unique[:, 0]] + frames[:, unique[:, 1]])
    return F2, np.concatenate([frames, mid], axis=1)


def case_files(name, num_frames):
    """(mesh path, frames path, frames to keep) of a case; a "-x4" case is subdivided and
    written once to a temporary folder (not timed)."""
    source = name[:-3] if name.endswith("-x4") else name
    mesh_path = os.path.join(DATA, source, f"{source}.obj")
    cache_path = os.path.join(DATA, source, f"{source}.pc2")
    if not name.endswith("-x4"):
        return mesh_path, cache_path, num_frames
    folder = os.path.join(tempfile.gettempdir(), "meshseg_skeleton_bench")
    os.makedirs(folder, exist_ok=True)
    out_mesh, out_cache = (os.path.join(folder, f"{name}.{ext}") for ext in ("obj", "pc2"))
    F, frames = load_sequence(mesh_path, cache_path)
    F, frames = subdivided(F, frames[:num_frames] if num_frames else frames)
    with open(out_mesh + ".tmp", "w") as out:
        np.savetxt(out, frames[0], fmt="v %.9g %.9g %.9g")
        np.savetxt(out, F + 1, fmt="f %d %d %d")
    write_pc2(out_cache + ".tmp", frames)
    os.replace(out_mesh + ".tmp", out_mesh)
    os.replace(out_cache + ".tmp", out_cache)
    return out_mesh, out_cache, None


def load_case(mesh_path, cache_path, num_frames):
    F, frames = load_sequence(mesh_path, cache_path)
    return F, frames[:num_frames] if num_frames else frames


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
        files = case_files(name, num_frames)
        times = []
        for _ in range(args.runs):
            start = time.perf_counter()
            F, frames = load_case(*files)
            read = time.perf_counter() - start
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
