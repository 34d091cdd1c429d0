#!/usr/bin/python3
"""Refit Rig's cost against a full Extract Skeleton, on the shared sequences.

Per sequence: extract_skeleton end to end (features on every frame, segmentation, merge, cuts
by motion, skeleton, rig), then skeleton_from_labels on the segmentation it found (what Refit
Rig runs after a merge or a split: no features, no boundary function), one after the other in
this process. Wall-clock and CPU seconds (process time, all threads), bones and RMS error of
both (they match: the same segments), and the load average when the sequence ran.

    /usr/bin/python3 bench/run_refit_bench.py [--only NAME ...]
"""

import argparse
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "addon"))
sys.path.insert(0, HERE)

from meshseg.animation import extract_skeleton, skeleton_from_labels  # noqa: E402
from run_rig_quality import SEQUENCES, load  # noqa: E402


def timed(call):
    wall, cpu = time.perf_counter(), time.process_time()
    out = call()
    return out, time.perf_counter() - wall, time.process_time() - cpu


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", default=None)
    args = parser.parse_args()
    names = args.only or SEQUENCES
    print("| sequence | extract: bones, RMS %, wall s, CPU s | refit: bones, RMS %, wall s, "
          "CPU s | refit / extract (wall) | load |")
    print("|---|---|---|---|---|")
    for name in names:
        F, frames = load(name)
        full, w_full, c_full = timed(lambda: extract_skeleton(F, frames))
        refit, w_refit, c_refit = timed(lambda: skeleton_from_labels(F, frames, full.face_labels))
        load_avg = os.getloadavg()[0]
        print(f"| {name} | {full.num_bones}, {full.error_percent:.3f}, {w_full:.2f}, "
              f"{c_full:.2f} | {refit.num_bones}, {refit.error_percent:.3f}, {w_refit:.2f}, "
              f"{c_refit:.2f} | {w_refit / w_full:.2f} | {load_avg:.1f} |", flush=True)


if __name__ == "__main__":
    main()
