#!/usr/bin/python3
"""Speed of the 33 edge features, per criterion and in total, against CGAL's sdf_values.

Time per criterion and in total of our 33 features, and in the same run CGAL's sdf_values on
the same mesh, with the ratio. Medians over repeats.

Usage: bench/run_feature_bench.py [--repeats N] [MESH ...]
Without meshes: the largest armadillo (284.off, 25.5k vertices) and the median-size model of
../shared/data/princeton-seg. Build first (scripts/setup.sh).
"""

import argparse
import glob
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.environ.get("MESHSEG_BUILD_DIR", os.path.join(ROOT, "build"))
PRINCETON = os.path.join(os.path.dirname(ROOT), "shared", "data", "princeton-seg", "off")


def off_vertex_count(path):
    with open(path) as f:
        f.readline()
        return int(f.readline().split()[0])


def default_meshes():
    if not os.path.isdir(PRINCETON):
        sys.exit(f"no meshes given and no Princeton data at {PRINCETON}")
    paths = sorted(glob.glob(os.path.join(PRINCETON, "*.off")), key=off_vertex_count)
    return [os.path.join(PRINCETON, "284.off"), paths[len(paths) // 2]]


def run(command):
    out = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    return dict(line.split()[:2] for line in out.splitlines() if len(line.split()) >= 2)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("meshes", nargs="*")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    ours_exe = os.path.join(BUILD, "bench", "bench_features")
    cgal_exe = os.path.join(BUILD, "bench", "bench_cgal_sdf")
    for path in args.meshes or default_meshes():
        ours = run([ours_exe, path, str(args.repeats)])
        print(f"== {os.path.relpath(path, ROOT)}: {ours['vertices']} vertices, {ours['faces']} faces, "
              f"median of {args.repeats}")
        for key, value in ours.items():
            if key.startswith("stage_"):
                print(f"  {key[len('stage_'):-len('_seconds_median')]:<18} {float(value):8.3f} s")
        print(f"  {'all 33 features':<18} {float(ours['features_total_seconds_median']):8.3f} s")
        sdf = float(ours["meshseg_sdf_seconds_median"])
        print(f"  {'our SDF alone':<18} {sdf:8.3f} s")
        if os.path.exists(cgal_exe):
            cgal = float(run([cgal_exe, path, str(max(1, min(args.repeats, 3)))])["cgal_sdf_seconds_median"])
            print(f"  {'CGAL sdf_values':<18} {cgal:8.3f} s   ratio CGAL / ours = {cgal / sdf:.1f}x")
        else:
            print("  CGAL sdf_values: not built (libcgal-dev missing)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
