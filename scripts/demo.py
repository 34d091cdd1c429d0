#!/usr/bin/python3
"""The main job on a bundled sample: load the mesh, compute the 33 edge features and print a
per-criterion summary and the time taken. Usage: scripts/demo.py [MESH]"""

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))

import numpy as np  # noqa: E402

import meshseg  # noqa: E402
from meshseg.progress import Stopwatch  # noqa: E402


def main(argv):
    path = argv[1] if len(argv) > 1 else os.path.join(ROOT, "blend_samples", "arm.off")
    timer = Stopwatch()
    mesh = meshseg.load_mesh(path)
    load_seconds = timer.restart()
    result = meshseg.edge_features(mesh.V, mesh.F)
    feature_seconds = timer.seconds()

    print(f"mesh {os.path.relpath(path)}: {mesh.num_vertices} vertices, {mesh.num_faces} "
          f"triangles, {len(result.edges)} edges")
    print(f"{'criterion':<18}{'min':>11}{'median':>11}{'max':>11}")
    for k, name in enumerate(result.criterion_names):
        column = result.vertex_criteria[:, k]
        print(f"{name:<18}{column.min():>11.4f}{np.median(column):>11.4f}{column.max():>11.4f}")
    angle = np.degrees(result.features[:, result.names.index("dihedral_angle")])
    print(f"{'dihedral (deg)':<18}{angle.min():>11.2f}{np.median(angle):>11.2f}{angle.max():>11.2f}")
    concave = np.count_nonzero(angle < -10.0)
    print(f"{concave} edges are concave by more than 10 degrees")
    stages = ", ".join(f"{stage} {seconds:.3f}" for stage, seconds in result.seconds.items())
    print(f"time: load {load_seconds:.3f} s, features {feature_seconds:.3f} s ({stages})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
