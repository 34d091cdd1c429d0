#!/usr/bin/python3
"""Segment a mesh and write a PNG with segment colours and the boundary loops drawn in black:
scripts/render_segmentation.py MESH OUT.png [--threshold T] [--azimuth A] [--elevation E] [--up 0|1|2]"""

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "addon"))

import numpy as np  # noqa: E402

import meshseg  # noqa: E402
from meshseg.preview import render, view_rotation, write_png  # noqa: E402
from meshseg.segmentation import Segmenter, segment_colors  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mesh")
    parser.add_argument("png")
    parser.add_argument("--threshold", type=float)
    parser.add_argument("--seg", help="draw this .seg file instead of segmenting")
    parser.add_argument("--azimuth", type=float, default=30.0)
    parser.add_argument("--elevation", type=float, default=20.0)
    parser.add_argument("--up", type=int, default=1)
    parser.add_argument("--size", type=int, default=600)
    args = parser.parse_args()
    mesh = meshseg.load_mesh(args.mesh)
    loops = []
    if args.seg:
        labels = np.loadtxt(args.seg, dtype=int)
    else:
        options = {} if args.threshold is None else {"threshold": args.threshold}
        result = Segmenter(mesh.V, mesh.F).segment(**options)
        labels, loops = result.face_labels, result.boundary_loops
        print(f"{result.num_segments} segments, {len(loops)} boundaries")
    colors = segment_colors(int(labels.max()) + 1)[labels]
    lines = [(mesh.V[np.append(l, l[0])], (0, 0, 0), 2) for l in loops]
    image = render(mesh.V, mesh.F, colors, size=args.size,
                   rotation=view_rotation(args.azimuth, args.elevation, args.up), polylines=lines)
    write_png(args.png, image)
    print(f"wrote {args.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
