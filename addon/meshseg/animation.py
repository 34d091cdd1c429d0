"""Kinematic skeletons and rigs of animated meshes (thesis 4.5, SPEC 6).

    result = extract_skeleton(F, frames)          # frames: (K, #V, 3), one connectivity F

(and skeleton_from_labels(F, frames, face_labels): steps 4 and 5 alone, on a segmentation
fixed by hand) runs, in order:

1. the boundary-edge function H on the reference frame (full features) and on every `step`-th
   frame (features reusing the reference's pose-invariant SDF and global curvature, frames in
   parallel in C++, see native/include/meshseg/animation.h);
2. the segmentation pipeline once, on the reference frame, with the per-edge maximum of H over
   the frames as the edge function: the union of the per-frame interest regions (SPEC 6);
3. small segments and segments that move as one are merged; segments that no single rigid
   motion explains are cut by motion where two rigid motions explain them best (a joint with
   no geometric crease, e.g. a twisting smooth tube), and the parts merged again (skeleton.h);
4. the kinematic skeleton: a joint at each boundary's centroid, a node at each segment's,
   positions per frame from the same vertices; a tree rooted at the largest segment;
5. the rig: one bone per segment, a rigid transform per segment and frame, skin weights, and
   the reconstruction error of linear blend skinning with them (rig.h).

Choices (documented once here and in the C++ headers):

* Reference frame: the first frame (option `reference_frame`). The rest or bind pose of
  animation files is nearly always the first frame, and Blender builds the armature's rest
  pose there; H is the maximum over all frames anyway, so the choice only fixes the geometry
  the contours are completed on and the pose bones are defined in.
* Threshold: unless `threshold` is given, the interest edges of the merged function are its
  top quarter of edges (never below 0): the maximum over K frames grows with K, so the literal
  union at H > 0 (threshold=0) swallows most of a long sequence.
* Root: per connected part, the segment of largest area (usually the torso); loops in the
  segment graph are broken by keeping the longest boundaries (maximum spanning tree).
* Weights: each vertex belongs to its segment, blended with the segment across the nearest
  boundary over a geodesic band, then refined by least squares against the frames.
* Refinement (refine_rig, on by default): weights and transforms are then fitted to the frames
  in turn (as SSDR does, Le and Deng 2014) with the joints kept: each child bone rotates about
  its head, which goes where its parent's transform takes it, and each vertex takes up to 4
  non-negative weights summing to 1 from bones near it in the skeleton (rig_refinement.h).
  The refined rig is kept only when its RMS error is lower (rig_refined says which); when
  holding every joint is worse, the joints whose two bones' motions agree on no point (within
  1.5% of the diagonal) are released and the others held.
* Articulated flag: the motion counts as articulated when the rig reproduces it within 2.2%
  of the bounding-box diagonal (RMS) and the enclosed volume stays within a factor 2 of the
  reference frame's (rig.h); cloth, which no rigid parts explain and which does not keep its
  volume, does not.

Options (skeleton_option_defaults(), skeleton_option_help()): rigid_tolerance, chain_cuts,
max_chain_bones, blend_width, refine_weights, root_bone and refine_rig, besides the segmentation options; every other choice is a named constant of
its C++ stage.

Bones, for building a Blender armature (see SkeletonResult): bone s deforms segment s (vertex
group s = weights[:, s]); bone_heads / bone_tails / bone_z_axes are in the coordinates of the
reference frame; bone_parents[s] is the parent bone (-1: root); transforms[k, s] is the 4x4
rigid motion of segment s from the reference frame to frame k, so (armature object at the
identity) pose_bone.matrix = transforms[k, s] @ rest_matrices()[s]; the rest matrices (and so
the roll) are computed once, in C++ (rig.h). With root_bone (the default) each connected part
also gets a non-deforming bone at its volume centre (root_bone_*), the parent of its root bone,
posed with that bone's transform: root_bone_transforms()[k, r] @ root_bone_rest_matrices[r].
"""

import json
import os
import time
from dataclasses import dataclass, field

import numpy as np

from . import _native
from ._arrays import as_faces
from .animation_io import as_frames
from .errors import MeshsegError
from .model import BoundaryModel, load_model
from .segmentation import Segmenter, segmentation_option_defaults


class SkeletonCancelled(MeshsegError):
    """extract_skeleton was cancelled (by `cancel` or by `progress` returning False)."""


def skeleton_option_defaults():
    """Defaults of the skeleton and rig options extract_skeleton accepts (read from the C++
    option structs), besides the segmentation options of segmentation_option_defaults()."""
    return dict(_native.skeleton_option_defaults())


def skeleton_option_help():
    """{option name: one line of help with its default and unit} for the skeleton and rig
    options (from the C++ bindings)."""
    return dict(_native.skeleton_option_help())


@dataclass
class SkeletonResult:
    """What extract_skeleton returns. K frames, #V vertices, S segments = S bones, J joints.

    Segmentation (one for all frames):
      face_labels (#F), vertex_labels (#V): segment 0..S-1, numbered by decreasing area.
      boundary_loops: closed vertex loops of the segmentation (before merging segments).
      motion_loops: closed vertex loops of the cuts made by motion (split_nonrigid_segments);
        num_motion_cuts: how many cuts.
    Kinematic skeleton (thesis 4.5; libigl layout):
      C (J+S, 3): points in the reference frame, rows 0..J-1 joints (the points the two parts
        turn about), rows J.. nodes (segment centroids, node s = row J+s).
      C_frames (K, J+S, 3): the same points in every frame.
      BE (#BE, 2): bone edges into C (node -> joint -> node); P (#BE): parent bone, -1 root.
      joint_segments (J, 2): (parent segment, child segment) of each joint.
      segment_parent (S): parent segment, -1 for a root; roots: the root segments.
    Rig (one bone per segment, bone s deforms segment s):
      weights (#V, S): rows non-negative, summing to 1, at most 4 non-zeros (2 with
        refine_rig=False).
      bone_heads, bone_tails, bone_z_axes (S, 3): rest bones in the reference frame; z_axes
        give the roll (Blender: EditBone.align_roll(z)).
      bone_rest_matrices (S, 4, 4): each bone's rest matrix (rest_matrices()).
      bone_parents (S): parent bone, -1 root; bone_connected (S): head == parent's tail.
      transforms (K, S, 4, 4): rigid motion of each bone from the reference frame to frame k
        (x_k = T @ [x, 1]); with refine_rig a child's head moves with its parent
        (T[k, child] @ head == T[k, parent] @ head): bones rotate about their joints.
      error_percent: RMS over vertices and frames of linear blend skinning with weights and
        transforms against the frames, % of the bounding-box diagonal; max_error_percent the
        largest vertex error; rigid_error_percent without blending; frame_error_percent (K).
      rig_refined: the weights and transforms are refine_rig's (False: the segmentation's rig,
        refine_rig off or no better).
      root_bone_children (R), root_bone_heads, root_bone_tails, root_bone_z_axes (R, 3),
        root_bone_rest_matrices (R, 4, 4), root_bone_names (R): the non-deforming root bones
        (option root_bone; R = 0 without), one per connected part at its volume centre
        (volume_centres (R, 3)): root bone r is the parent of bone root_bone_children[r] (whose
        bone_parents is -1) and moves with it (root_bone_transforms()); no weights column, not
        in num_bones. root_bone_samples_outside: of its 9 samples, how many are outside.
      bone_names (S): Blender-convention names (bone_names.h): by place (root, spine, neck,
        head, tail, arm, leg, bone) and position in their chain, ".L" / ".R" for bones that
        mirror each other across the rest pose's symmetry plane, so pose mirroring works.
      bone_samples_outside: of 9 points per bone, how many lie outside the rest mesh (winding
        number below 0.5) after bone points outside were moved in (bone_samples_outside_before:
        before).
      articulated: False when the rig cannot reproduce the motion (error above 2.2%) or the
        enclosed volume changes beyond a factor 2 (min_volume_ratio, max_volume_ratio over the
        frames): not a skeletal motion (e.g. cloth).
    reference_frame, frames_used (the frames H was computed on), bbox_diagonal, warnings (what the
    user may want to act on: contours that could not be closed), unjointed_loops (boundaries that
    got no joint, and why: normal), seconds per stage, options (all options used).
    """

    face_labels: np.ndarray
    vertex_labels: np.ndarray
    num_segments: int
    boundary_loops: list
    C: np.ndarray
    C_frames: np.ndarray
    BE: np.ndarray
    P: np.ndarray
    num_joints: int
    joint_segments: np.ndarray
    segment_parent: np.ndarray
    roots: list
    weights: np.ndarray
    bone_heads: np.ndarray
    bone_tails: np.ndarray
    bone_z_axes: np.ndarray
    bone_parents: np.ndarray
    bone_connected: np.ndarray
    bone_rest_matrices: np.ndarray
    transforms: np.ndarray
    error_percent: float
    max_error_percent: float
    rigid_error_percent: float
    core_error_percent: float
    frame_error_percent: np.ndarray
    articulated: bool
    reference_frame: int
    frames_used: np.ndarray
    bbox_diagonal: float
    H_max: np.ndarray = None
    motion_loops: list = field(default_factory=list)
    num_motion_cuts: int = 0
    rig_refined: bool = False
    bone_names: list = field(default_factory=list)
    root_bone_children: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    root_bone_heads: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    root_bone_tails: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    root_bone_z_axes: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    root_bone_rest_matrices: np.ndarray = field(default_factory=lambda: np.zeros((0, 4, 4)))
    root_bone_names: list = field(default_factory=list)
    root_bone_samples_outside: int = 0
    volume_centres: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    bone_samples_outside: int = 0
    bone_samples_outside_before: int = 0
    min_volume_ratio: float = 1.0
    max_volume_ratio: float = 1.0
    warnings: list = field(default_factory=list)
    unjointed_loops: list = field(default_factory=list)
    seconds: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)

    @property
    def num_bones(self):
        return len(self.bone_heads)

    @property
    def num_root_bones(self):
        return len(self.root_bone_children)

    def root_bone_transforms(self):
        """(K, R, 4, 4) motion of each root bone: its child's (transforms[:, child])."""
        return self.transforms[:, np.asarray(self.root_bone_children, dtype=np.int64)]

    @property
    def joints(self):
        """(J, 3) joint positions in the reference frame."""
        return self.C[:self.num_joints]

    @property
    def joint_tracks(self):
        """(K, J, 3) joint positions per frame."""
        return self.C_frames[:, :self.num_joints]

    def rest_matrices(self):
        """(S, 4, 4) rest matrix of each bone (Blender's Bone.matrix_local), as the C++ rig
        computes it: columns x = y cross z, y (along the bone), z (roll axis), head."""
        return self.bone_rest_matrices

    def pose_matrices(self, k):
        """(S, 4, 4) armature-space matrix of each bone in frame k (PoseBone.matrix)."""
        return self.transforms[k] @ self.rest_matrices()

    def bone_positions(self, k):
        """(S, 3), (S, 3): heads and tails of the bones in frame k."""
        T = self.transforms[k]
        heads = np.einsum("sij,sj->si", T[:, :3, :3], self.bone_heads) + T[:, :3, 3]
        tails = np.einsum("sij,sj->si", T[:, :3, :3], self.bone_tails) + T[:, :3, 3]
        return heads, tails

    def skin(self, V):
        """(K, #V, 3) linear blend skinning of the (#V, 3) positions V; with the reference
        frame's positions it reproduces the input frames within error_percent."""
        V = np.asarray(V, dtype=np.float64)
        if V.shape != (len(self.weights), 3):
            raise ValueError(f"skin() needs ({len(self.weights)}, 3) positions, got {V.shape}")
        Vh = np.concatenate([V, np.ones((len(V), 1))], axis=1)
        out = np.empty((len(self.transforms), len(V), 3))
        for k, T in enumerate(self.transforms):
            per_bone = np.einsum("sij,vj->vsi", T[:, :3, :], Vh)
            out[k] = np.einsum("vs,vsi->vi", self.weights, per_bone)
        return out

    def summary(self):
        """A dict of the scalars and small arrays (what the JSON output holds)."""
        return {
            "num_frames": int(len(self.transforms)),
            "num_vertices": int(len(self.vertex_labels)),
            "num_segments": int(self.num_segments),
            "num_joints": int(self.num_joints),
            "num_bones": int(self.num_bones),
            "reference_frame": int(self.reference_frame),
            "frames_used": [int(k) for k in self.frames_used],
            "bbox_diagonal": float(self.bbox_diagonal),
            "error_percent": float(self.error_percent),
            "max_error_percent": float(self.max_error_percent),
            "rigid_error_percent": float(self.rigid_error_percent),
            "core_error_percent": float(self.core_error_percent),
            "articulated": bool(self.articulated),
            "num_motion_cuts": int(self.num_motion_cuts),
            "rig_refined": bool(self.rig_refined),
            "min_volume_ratio": float(self.min_volume_ratio),
            "max_volume_ratio": float(self.max_volume_ratio),
            "roots": [int(r) for r in self.roots],
            "warnings": list(self.warnings),
            "seconds": {k: float(v) for k, v in self.seconds.items()},
            "options": self.options,
        }


def _split_options(options):
    seg_defaults = segmentation_option_defaults()
    skel_defaults = skeleton_option_defaults()
    seg, skel = {}, {}
    for name, value in options.items():
        if name in seg_defaults:
            seg[name] = value
        elif name in skel_defaults:
            skel[name] = value
        else:
            known = sorted(list(seg_defaults) + list(skel_defaults))
            raise ValueError(f"unknown extract_skeleton option {name!r} (known: {', '.join(known)})")
    return seg, skel


def _cancel_requested(cancel):
    if cancel is None:
        return False
    if hasattr(cancel, "is_set"):
        return cancel.is_set()
    return bool(cancel())


def _checked_reference(F, frames, reference_frame):
    """(index of the reference frame, its (#V, 3) positions, #E of its mesh, a MeshHandle of
    it) after checking the frame index and that F and the frames are one mesh; ValueError
    naming what is wrong. While the handle lives, every native call on the reference frame
    (features, the frame evaluator, the segmentation, the rig) shares its one mesh instead of
    building its own (the OpenMesh build is serial: 0.07 s at 40k vertices)."""
    K, nv = frames.shape[0], frames.shape[1]
    if not isinstance(reference_frame, (int, np.integer)) or not -K <= reference_frame < K:
        raise ValueError(f"reference_frame {reference_frame!r} out of range for {K} frames")
    reference_frame = int(reference_frame) % K
    V = frames[reference_frame]
    if len(F) and F.max() >= nv:
        raise ValueError(f"F refers to vertex {int(F.max())} but the frames have {nv} vertices "
                         "per frame (frames of another mesh?)")
    handle = _native.MeshHandle(V, F)
    if handle.num_vertices != nv:
        raise ValueError(f"frames have {nv} vertices, F's mesh has {handle.num_vertices}")
    return reference_frame, V, handle.num_edges, handle


def extract_skeleton(F, frames, step=1, model=None, reference_frame=0, H=None, progress=None,
                     cancel=None, frames_per_call=None, **options):
    """Segment an animated mesh once for all frames and extract its skeleton and rig.

    F: (#F, 3) triangles. frames: (K, #V, 3) positions (or a list of #V by 3 arrays; a single
    #V by 3 array is one frame, which gives a static segmentation and an identity motion).
    step: compute H on every step-th frame (the reference frame always); the rig is fitted to
      all K frames regardless.
    model: a BoundaryModel, a model file path, or None for the shipped default.
    reference_frame: index of the frame the segmentation and the rest pose are built on.
    H: skip the model: an (#E,) edge function, or (n, #E) per-frame values whose maximum is
      used (edges in mesh_edges order); for tests and for callers that have H already.
    progress: callable(fraction in [0, 1], message), called between frames from the calling
      thread; returning False cancels.
    cancel: callable returning True, or a threading.Event, polled between frames; cancelling
      raises SkeletonCancelled.
    frames_per_call: frames per native call (default 4 per core); smaller = finer progress.
    options: segmentation options (segmentation_option_defaults()), and skeleton and rig
      options (skeleton_option_defaults(), skeleton_option_help()).

    Raises ValueError for bad input (naming it): shapes, NaN positions, a vertex count that
    differs between frames, a reference frame out of range, an unknown option.
    """
    F = as_faces(F)
    frames = as_frames(frames)
    K, nv = frames.shape[0], frames.shape[1]
    if not isinstance(step, (int, np.integer)) or step < 1:
        raise ValueError(f"step must be an integer >= 1, got {step!r}")
    # `mesh` is held to the end: the calls below share its native mesh.
    reference_frame, V, num_edges, mesh = _checked_reference(F, frames, reference_frame)
    seg_options, skel_options = _split_options(options)
    flat = frames.reshape(K, 3 * nv)
    seconds = {}

    def report(fraction, message):
        if _cancel_requested(cancel):
            raise SkeletonCancelled("extract_skeleton cancelled")
        if progress is not None and progress(float(fraction), message) is False:
            raise SkeletonCancelled("extract_skeleton cancelled")

    used = np.unique(np.concatenate([np.arange(0, K, step), [reference_frame]]))
    report(0.0, "boundary function of the reference frame")
    if H is None:
        from .features import edge_features

        if not isinstance(model, BoundaryModel):
            model = load_model(model)
        t = time.perf_counter()
        ref = edge_features(V, F)
        H_max = model.evaluate(ref.features)
        seconds["reference_features"] = time.perf_counter() - t
        others = used[used != reference_frame]
        chunk = frames_per_call or 4 * (os.cpu_count() or 1)
        seconds["frame_features"] = 0.0
        t = time.perf_counter()
        # The reference's topology and the pose-invariant votes, prepared once for all chunks.
        evaluator = _native.FrameBoundaryEvaluator(
            V, F, ref.vertex_criteria, model.feature, model.threshold, model.polarity,
            model.alpha, len(model.feature_names)) if len(others) else None
        for start in range(0, len(others), chunk):
            report(0.05 + 0.85 * start / max(1, len(others)),
                   f"boundary function, frame {others[start]} of {K}")
            idx = others[start:start + chunk]
            if idx[-1] - idx[0] == len(idx) - 1:
                rows = flat[idx[0]:idx[-1] + 1]  # consecutive frames: a view, no copy
            else:
                rows = np.ascontiguousarray(flat[idx])
            _, h_max, _ = evaluator.evaluate(rows, keep_frames=False)  # no n x #E array
            np.maximum(H_max, h_max, out=H_max)
        del evaluator  # its posed meshes and buffers (tens of MB per thread) before the rig
        seconds["frame_features"] = time.perf_counter() - t
    else:
        H = np.asarray(H, dtype=np.float64)
        if H.ndim == 2:
            H = H.max(axis=0)
        if H.shape != (num_edges,):
            raise ValueError(f"H must have one value per edge ({num_edges}) or shape (n, "
                             f"{num_edges}), got {np.shape(H)}")
        if not np.all(np.isfinite(H)):
            raise ValueError("H has a non-finite value")
        H_max = np.ascontiguousarray(H)
    if "threshold" not in seg_options:
        seg_options["threshold"] = float(_native.merged_interest_threshold(H_max))
    # The merged function's threshold is its top quarter (merged_interest_threshold), so the
    # static level selection stays off unless asked for.
    seg_options.setdefault("levels", 1)
    # Motion boundaries are where the parts move apart, whatever the reference frame's shape
    # there (a straight elbow is flat, a bent one convex outside), so convex loops stay.
    seg_options.setdefault("keep_convex_loops", True)
    # The merge's score and the band rule were chosen on shape boundaries, not on motion ones.
    seg_options.setdefault("merge_weak_boundaries", False)
    seg_options.setdefault("max_band_height", 0.0)
    report(0.9, "segmentation of the reference frame")
    t = time.perf_counter()
    segmentation = Segmenter(V, F, H=H_max).segment(**seg_options)
    seconds["segmentation"] = time.perf_counter() - t
    report(0.95, "skeleton and rig")
    out = _native.skeleton_and_rig(V, F, flat, segmentation.face_labels.astype(np.int32),
                                   [list(map(int, l)) for l in segmentation.boundary_loops],
                                   skel_options)
    seconds.update(out["seconds"])
    all_options = dict(segmentation_option_defaults())
    all_options.update(skeleton_option_defaults())
    all_options.update(options)
    all_options.update(step=int(step), reference_frame=reference_frame,
                       threshold=seg_options["threshold"])
    result = _skeleton_result(out, V, reference_frame, boundary_loops=segmentation.boundary_loops,
                              frames_used=used, H_max=H_max,
                              warnings=list(segmentation.warnings), seconds=seconds,
                              options=all_options)
    report(1.0, "done")
    return result


def _skeleton_result(out, V, reference_frame, **fields):
    """A SkeletonResult from the native skeleton_and_rig / skeleton_from_labels dict."""
    S = out["num_segments"]
    K = len(out["transforms"])
    transforms = np.zeros((K, S, 4, 4))
    T = out["transforms"].reshape(K, S, 12)
    transforms[:, :, :3, :3] = T[:, :, :9].reshape(K, S, 3, 3)
    transforms[:, :, :3, 3] = T[:, :, 9:]
    transforms[:, :, 3, 3] = 1.0
    J = out["num_joints"]
    return SkeletonResult(
        face_labels=out["face_labels"], vertex_labels=out["vertex_labels"], num_segments=S,
        C=out["C"], C_frames=out["C_frames"].reshape(K, out["C"].shape[0], 3), BE=out["BE"],
        P=out["P"], num_joints=J, joint_segments=out["joint_segments"].reshape(J, 2),
        segment_parent=out["segment_parent"], roots=list(out["roots"]), weights=out["weights"],
        bone_heads=out["bone_heads"], bone_tails=out["bone_tails"],
        bone_z_axes=out["bone_z_axes"], bone_parents=out["bone_parents"],
        bone_connected=out["bone_connected"],
        bone_rest_matrices=out["rest_matrices"].reshape(S, 4, 4), transforms=transforms,
        error_percent=out["error_percent"], max_error_percent=out["max_error_percent"],
        rigid_error_percent=out["rigid_error_percent"],
        core_error_percent=out["core_error_percent"],
        frame_error_percent=out["frame_error_percent"], articulated=bool(out["articulated"]),
        reference_frame=reference_frame,
        bbox_diagonal=float(np.linalg.norm(V.max(0) - V.min(0))),
        motion_loops=[list(map(int, l)) for l in out["split_loops"]],
        num_motion_cuts=int(out["num_splits"]), rig_refined=bool(out["rig_refined"]),
        bone_names=list(out["bone_names"]),
        root_bone_children=np.asarray(out["root_bone_children"]),
        root_bone_heads=out["root_bone_heads"], root_bone_tails=out["root_bone_tails"],
        root_bone_z_axes=out["root_bone_z_axes"],
        root_bone_rest_matrices=out["root_rest_matrices"].reshape(-1, 4, 4),
        root_bone_names=list(out["root_bone_names"]),
        root_bone_samples_outside=int(out["root_bone_samples_outside"]),
        volume_centres=out["volume_centres"],
        bone_samples_outside=int(out["bone_samples_outside"]),
        bone_samples_outside_before=int(out["bone_samples_outside_before"]),
        min_volume_ratio=float(out["min_volume_ratio"]),
        max_volume_ratio=float(out["max_volume_ratio"]),
        unjointed_loops=list(out["unjointed_loops"]), **fields)


def skeleton_from_labels(F, frames, face_labels, reference_frame=0, **options):
    """The kinematic skeleton and rig of a given segmentation, as it is: for a result fixed by
    hand (segments merged, or one split at a painted loop). No boundary function, no merge of
    segments and no cut by motion (extract_skeleton runs those); a joint between every two
    touching segments where the tree allows it (the borders between labels are the boundary
    loops), and the rig fitted and refined as extract_skeleton's (skeleton_from_labels.h).

    F: (#F, 3) triangles. frames: (K, #V, 3) positions (as extract_skeleton takes them).
    face_labels: (#F,) non-negative segment ids; renumbered 0.. by decreasing area in the
      result (result.face_labels), ids that no face has dropped.
    reference_frame: the rest pose's frame.
    options: the skeleton and rig options of skeleton_option_defaults() (rigid_tolerance is
      accepted and not used: nothing is merged).

    Returns a SkeletonResult: boundary_loops are the label borders (one vertex path per run of
    edges between two segments), frames_used all frames, H_max None, num_motion_cuts 0.
    Raises ValueError for bad input (shapes, NaN positions, labels of the wrong length or
    negative, an unknown option).
    """
    F = as_faces(F)
    frames = as_frames(frames)
    K, nv = frames.shape[0], frames.shape[1]
    reference_frame, V, _, mesh = _checked_reference(F, frames, reference_frame)
    skel_defaults = skeleton_option_defaults()
    unknown = sorted(set(options) - set(skel_defaults))
    if unknown:
        raise ValueError(f"unknown skeleton_from_labels option {unknown[0]!r} (known: "
                         f"{', '.join(sorted(skel_defaults))})")
    labels = np.asarray(face_labels)
    if labels.shape != (len(F),):
        raise ValueError(f"face_labels must have one label per face ({len(F)}), got shape "
                         f"{labels.shape}")
    if labels.size and not np.issubdtype(labels.dtype, np.integer):
        if not np.all(np.isfinite(labels)) or np.any(labels != np.round(labels)):
            raise ValueError("face_labels must be integers")
    if labels.size and labels.min() < 0:
        raise ValueError("face_labels has a negative label")
    if labels.size and labels.max() > np.iinfo(np.int32).max:
        raise ValueError("face_labels has a label too large for 32 bits")
    t = time.perf_counter()
    out = _native.skeleton_from_labels(V, F, frames.reshape(K, 3 * nv),
                                       labels.astype(np.int32), dict(options))
    del mesh  # (shared by the call above)
    seconds = dict(out["seconds"])
    seconds["total"] = time.perf_counter() - t
    all_options = dict(skel_defaults)
    all_options.update(options)
    all_options.update(reference_frame=reference_frame)
    return _skeleton_result(out, V, reference_frame,
                            boundary_loops=[list(map(int, l)) for l in out["boundary_loops"]],
                            frames_used=np.arange(K), seconds=seconds, options=all_options)


def save_skeleton(result, path_prefix):
    """Write <prefix>.json (summary, bones, parents, joints) and <prefix>.npz (every array).
    Returns the two paths."""
    summary = result.summary()
    summary.update(
        bones=[{"index": s, "segment": s, "parent": int(result.bone_parents[s]),
                "name": result.bone_names[s] if s < len(result.bone_names) else f"bone_{s}",
                "head": result.bone_heads[s].tolist(), "tail": result.bone_tails[s].tolist(),
                "z_axis": result.bone_z_axes[s].tolist(),
                "connected": bool(result.bone_connected[s])}
               for s in range(result.num_bones)],
        root_bones=[{"index": r, "child": int(result.root_bone_children[r]),
                     "name": result.root_bone_names[r], "deform": False,
                     "head": result.root_bone_heads[r].tolist(),
                     "tail": result.root_bone_tails[r].tolist(),
                     "z_axis": result.root_bone_z_axes[r].tolist()}
                    for r in range(result.num_root_bones)],
        skeleton={"C": result.C.tolist(), "BE": result.BE.tolist(), "P": result.P.tolist(),
                  "num_joints": int(result.num_joints),
                  "joint_segments": result.joint_segments.tolist(),
                  "segment_parent": result.segment_parent.tolist()})
    json_path, npz_path = f"{path_prefix}.json", f"{path_prefix}.npz"
    with open(json_path, "w") as out:
        json.dump(summary, out, indent=1)
        out.write("\n")
    np.savez_compressed(
        npz_path, face_labels=result.face_labels, vertex_labels=result.vertex_labels,
        C=result.C, C_frames=result.C_frames, joint_tracks=result.joint_tracks, BE=result.BE,
        P=result.P, joint_segments=result.joint_segments, segment_parent=result.segment_parent,
        weights=result.weights, bone_heads=result.bone_heads, bone_tails=result.bone_tails,
        bone_z_axes=result.bone_z_axes, bone_parents=result.bone_parents,
        bone_connected=result.bone_connected, transforms=result.transforms,
        root_bone_children=result.root_bone_children, root_bone_heads=result.root_bone_heads,
        root_bone_tails=result.root_bone_tails,
        root_bone_rest_matrices=result.root_bone_rest_matrices,
        rest_matrices=result.rest_matrices(), frame_error_percent=result.frame_error_percent,
        error_percent=result.error_percent, articulated=result.articulated)
    return json_path, npz_path
