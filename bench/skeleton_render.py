"""Pictures for run_skeleton_quality.py --render (a helper module, it measures nothing).

Segmentations and skeletons drawn with meshseg's preview renderer (meshseg/preview.py):
segment colours, the skeleton on top, true joints as dots.

    render_png(path, V, F, face_labels, points=C, edges=BE, view="front")
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "addon"))

from meshseg.preview import render as render_mesh, write_png  # noqa: E402
from meshseg.segmentation import segment_colors  # noqa: E402

VIEWS = {
    # (right, up) axes of the image in world coordinates; the viewer looks along right x up.
    "front": (np.array([1.0, 0, 0]), np.array([0, 1.0, 0])),
    "side": (np.array([0, 0, -1.0]), np.array([0, 1.0, 0])),
    "top": (np.array([1.0, 0, 0]), np.array([0, 0, -1.0])),
    "front_z": (np.array([1.0, 0, 0]), np.array([0, 0, 1.0])),
    "side_z": (np.array([0, 1.0, 0]), np.array([0, 0, 1.0])),
}


def render(V, F, face_labels, points=None, edges=None, point_colors=None, view="front",
           size=400, extra_points=None):
    """Image with segment colours; skeleton (points, edges index pairs into points) on top;
    extra_points (e.g. the true joints) as small black discs."""
    right, up = VIEWS[view]
    rotation = np.array([right, up, np.cross(right, up)])
    n = int(face_labels.max()) + 1 if len(face_labels) else 1
    lines, dots = [], []
    if points is not None and len(points):
        points = np.asarray(points, float)
        if edges is not None:
            lines = [(points[[a, b]], (20, 20, 20), 2) for a, b in edges]
        dots = [(points[i:i + 1], (200, 0, 0) if point_colors is None else tuple(point_colors[i]), 4)
                for i in range(len(points))]
    if extra_points is not None and len(extra_points):
        dots.append((np.asarray(extra_points, float), (0, 0, 0), 2.5))
    return render_mesh(V, F, segment_colors(n)[face_labels], size=size, rotation=rotation,
                       polylines=lines, points=dots)


def render_png(path, V, F, face_labels, **kwargs):
    write_png(path, render(V, F, face_labels, **kwargs))


def montage(images, columns):
    h, w, _ = images[0].shape
    rows = (len(images) + columns - 1) // columns
    out = np.full((rows * h, columns * w, 3), 255, np.uint8)
    for i, im in enumerate(images):
        r, c = divmod(i, columns)
        out[r * h:(r + 1) * h, c * w:(c + 1) * w] = im
    return out
