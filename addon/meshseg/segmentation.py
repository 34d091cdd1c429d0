"""Segmentation (thesis 4.3.2, SPEC 4): from the learned boundary-edge function H to closed
boundaries and labels. `segment(V, F)` is the one-shot; `Segmenter` computes features and H
once, and its `segment()` can then be called again with another threshold or other options at
the cost of the pipeline alone. The options are those of segmentation_option_help()."""

import time
from dataclasses import dataclass, field

import numpy as np

from . import _native
from ._arrays import as_faces, as_vertices
from .errors import Cancelled
from .features import boundary_function
from .model import BoundaryModel, load_model


Progress = _native.Progress  # pass as `progress`: state() and cancel() from another thread


def segmentation_option_defaults():
    """Default options of segment(), read from the C++ SegmentationOptions struct."""
    return dict(_native.segmentation_option_defaults())


def segmentation_option_help():
    """One line of help per option of segment() (the default included), from the C++ binding:
    {option name: help}."""
    return dict(_native.segmentation_option_help())


def level_thresholds(**options):
    """The thresholds segment() tries with these options (the level kept is one of them)."""
    return list(_native.segmentation_level_thresholds(dict(options)))


@dataclass
class SegmentationResult:
    """face_labels (#F), vertex_labels (#V), num_segments, boundary_loops (lists of vertex
    indices, closed), warnings, seconds per stage (features and H included when computed),
    the interest threshold of the level kept, the boundary evidence (sum of H |e| over the
    boundary edges) that chose it, and how many boundary loops were added from other levels."""

    face_labels: np.ndarray
    vertex_labels: np.ndarray
    num_segments: int
    boundary_loops: list
    warnings: list = field(default_factory=list)
    seconds: dict = field(default_factory=dict)
    num_regions: int = 0
    threshold: float = 0.0
    boundary_evidence: float = 0.0
    added_loops: int = 0


class Segmenter:
    """Features and H of one mesh, computed once, for several segmentations. progress: a
    Progress that reports the feature stages and cancels them (raises errors.Cancelled)."""

    def __init__(self, V, F, model=None, H=None, progress=None, **feature_options):
        self.V = as_vertices(V)
        self.F = as_faces(F)
        self.seconds = {}
        self.feature_seconds = {}  # per native feature stage, when the features are computed here
        # Built (or found) once; the features and every segment() of this V, F reuse it.
        self._mesh = _native.MeshHandle(self.V, self.F)
        if H is None:
            if not isinstance(model, BoundaryModel):
                model = load_model(model)
            t = time.perf_counter()
            # Features and H together, block by block (the #E by 33 matrix is never held).
            self.edges, self.H, stages = boundary_function(self.V, self.F, model,
                                                           progress=progress, **feature_options)
            self.seconds["features"] = time.perf_counter() - t
            self.seconds["boundary_function"] = 0.0  # included in features
            self.feature_seconds = stages
            if progress is not None and progress.cancelled:
                raise Cancelled("cancelled")
        else:
            self.edges = self._mesh.edges()
            self.H = np.ascontiguousarray(H, dtype=np.float64)
            if self.H.shape != (len(self.edges),):
                raise ValueError(f"H must have one value per edge ({len(self.edges)}), got shape {self.H.shape}")

    def segment(self, user_edges=(), progress=None, **options):
        """Run the pipeline. user_edges: lists of edge indices, or of (a, b) vertex pairs, each
        an extra interest region (the thesis' paintbrush). progress: a Progress that reports
        and cancels it (raises errors.Cancelled)."""
        regions = [self._edge_indices(r) for r in user_edges]
        try:
            out = _native.segment(self.V, self.F, self.H, dict(options), regions, progress)
        except _native.Cancelled:
            raise Cancelled("segment cancelled") from None
        seconds = dict(self.seconds)
        seconds.update(out["seconds"])
        return SegmentationResult(out["face_labels"], out["vertex_labels"], out["num_segments"],
                                  [np.asarray(l, dtype=np.int32) for l in out["boundary_loops"]],
                                  list(out["warnings"]), seconds, out["num_regions"],
                                  out["threshold"], out["boundary_evidence"], out["added_loops"])

    def _edge_indices(self, region):
        region = np.asarray(region)
        if region.ndim == 2 and region.shape[1] == 2:
            lookup = {(int(a), int(b)): i for i, (a, b) in enumerate(self.edges)}
            out = []
            for a, b in region:
                key = (min(int(a), int(b)), max(int(a), int(b)))
                if key not in lookup:
                    raise ValueError(f"user edge ({a}, {b}) is not an edge of the mesh")
                out.append(lookup[key])
            return out
        if region.ndim != 1 or not np.issubdtype(region.dtype, np.integer) and region.size:
            raise ValueError("a user region is a list of edge indices or of (a, b) vertex pairs")
        return [int(e) for e in region]


def segment(V, F, model=None, H=None, user_edges=(), progress=None, **options):
    """One-shot segmentation of the triangle mesh (V, F) with the model (path, BoundaryModel or
    None for the shipped default), or with a given edge function H; options as
    segmentation_option_help(). To try several options on one mesh, use a Segmenter.
    progress: a Progress to watch (state()) or cancel (cancel()) it from another thread."""
    return Segmenter(V, F, model=model, H=H, progress=progress).segment(
        user_edges=user_edges, progress=progress, **options)


def write_seg(path, face_labels):
    """Princeton layout: one label per line, line i for face i."""
    labels = np.asarray(face_labels, dtype=np.int64).ravel()
    # The bytes np.savetxt(fmt="%d") wrote, 4x faster (1.8 s for 3.2M faces with savetxt).
    text = "\n".join(map(str, labels.tolist())) + "\n" if len(labels) else ""
    with open(path, "wb") as out:
        out.write(text.encode("ascii"))


def segment_colors(num_segments):
    """Distinct RGB colours (0-255), one per segment, deterministic."""
    golden = 0.618033988749895
    colors = []
    for i in range(num_segments):
        h = (0.11 + i * golden) % 1.0
        s, v = 0.65 + 0.25 * ((i // 7) % 2), 0.95 - 0.2 * ((i // 3) % 2)
        k = np.array([5.0, 3.0, 1.0]) + h * 6.0
        rgb = v - v * s * np.clip(np.minimum(k % 6.0, 4.0 - k % 6.0), 0.0, 1.0)
        colors.append(tuple(int(round(255 * c)) for c in rgb))
    return np.array(colors, dtype=np.uint8).reshape(-1, 3)


def write_colored_ply(path, V, F, face_labels):
    """ASCII PLY with one colour per face from its segment."""
    colors = segment_colors(int(np.max(face_labels)) + 1 if len(face_labels) else 0)
    with open(path, "w") as out:
        out.write("ply\nformat ascii 1.0\ncomment meshseg segmentation\n")
        out.write(f"element vertex {len(V)}\nproperty double x\nproperty double y\nproperty double z\n")
        out.write(f"element face {len(F)}\nproperty list uchar int vertex_indices\n")
        out.write("property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n")
        np.savetxt(out, V, fmt="%.9g")
        rows = np.column_stack([np.full(len(F), 3), F, colors[face_labels]])
        np.savetxt(out, rows, fmt="%d")
