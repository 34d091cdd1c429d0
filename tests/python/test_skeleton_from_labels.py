"""meshseg.animation.skeleton_from_labels: the skeleton and rig of a given segmentation (a
result fixed by hand), with no boundary function, merge or cut by motion."""

import numpy as np
import pytest

import meshseg.features
from meshseg import _native
from meshseg.animation import extract_skeleton, skeleton_from_labels
from test_animation import ring_H, two_joint_arm


def arm_labels(V, F, cuts):
    """Face labels of the arm by the z of the face centroid: one part between each two cuts."""
    z = V[F].mean(axis=1)[:, 2]
    return np.searchsorted(np.sort(cuts), z).astype(np.int32)


@pytest.fixture(scope="module")
def arm():
    return two_joint_arm([0, 0.4, 0.8, 0.4, -0.3], [0, 0.3, -0.5, 0.9, 0.2])


def test_true_labels_give_the_true_joints_and_extract_skeletons_rig(arm):
    V, F, frames, joints = arm
    r = skeleton_from_labels(F, frames, arm_labels(V, F, [-0.5, 0.5]))
    diagonal = np.linalg.norm(V.max(0) - V.min(0))
    assert r.num_segments == 3 and r.num_joints == 2 and r.num_bones == 3
    for j in joints:
        assert np.min(np.linalg.norm(r.joints - j, axis=1)) < 0.01 * diagonal
    assert r.error_percent < 1.0 and r.articulated
    assert np.allclose(r.weights.sum(axis=1), 1.0) and r.weights.min() >= 0
    assert np.count_nonzero(r.weights, axis=1).max() <= 4
    assert r.num_motion_cuts == 0 and r.motion_loops == [] and r.H_max is None
    assert list(r.frames_used) == list(range(len(frames)))
    assert set(r.seconds) >= {"skeleton", "rig", "total"}
    assert len(r.boundary_loops) == 2
    # Linear blend skinning with the result reproduces its own error figure.
    skinned = r.skin(frames[0])
    rms = np.sqrt(np.mean(np.sum((skinned - frames) ** 2, axis=2))) / diagonal * 100
    assert abs(rms - r.error_percent) < 1e-6
    # extract_skeleton, segmenting the same parts, gives the same rig.
    full = extract_skeleton(F, frames, H=ring_H(V, F, [-0.5, 0.5]))
    assert full.num_segments == 3
    assert abs(full.error_percent - r.error_percent) < 0.05


def test_labels_are_kept_as_given_and_renumbered_by_area(arm):
    V, F, frames, _ = arm
    # Four parts: the middle one cut in two halves that move as one (extract_skeleton would
    # merge them); ids arbitrary.
    labels = arm_labels(V, F, [-0.5, 0.0, 0.5])
    ids = np.array([70, 5, 900, 12], np.int64)[labels]
    r = skeleton_from_labels(F, frames, ids, rigid_tolerance=0.05)
    assert r.num_segments == 4 and r.num_joints == 3
    assert sorted(np.unique(r.face_labels)) == [0, 1, 2, 3]
    for a in range(4):  # one id, one label
        assert len(np.unique(r.face_labels[labels == a])) == 1
    area = np.bincount(r.face_labels, weights=np.linalg.norm(
        np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1))
    assert np.all(np.diff(area) <= 1e-9)


def test_fewer_segments_than_parts_fit_worse(arm):
    V, F, frames, _ = arm
    good = skeleton_from_labels(F, frames, arm_labels(V, F, [-0.5, 0.5]))
    merged = skeleton_from_labels(F, frames, arm_labels(V, F, [-0.5]))
    one = skeleton_from_labels(F, frames, np.zeros(len(F), np.int32))
    assert merged.num_segments == 2 and merged.num_joints == 1
    assert one.num_segments == 1 and one.num_joints == 0 and one.boundary_loops == []
    assert good.error_percent < merged.error_percent < one.error_percent


def test_no_boundary_function_is_computed(arm, monkeypatch):
    V, F, frames, _ = arm

    def refuse(*args, **kwargs):
        raise AssertionError("skeleton_from_labels computed features or H")

    monkeypatch.setattr(meshseg.features, "edge_features", refuse)
    monkeypatch.setattr(_native, "frame_boundary_functions", refuse)
    r = skeleton_from_labels(F, frames, arm_labels(V, F, [-0.5, 0.5]))
    assert r.num_segments == 3


@pytest.mark.parametrize("labels, options, message", [
    (lambda n: np.zeros(n - 1, np.int32), {}, "one label per face"),
    (lambda n: -np.ones(n, np.int32), {}, "negative"),
    (lambda n: np.full(n, 0.5), {}, "integers"),
    (lambda n: np.zeros(n, np.int32), {"threshold": 0.3}, "unknown skeleton_from_labels option"),
    (lambda n: np.zeros(n, np.int32), {"blend_width": 0.0}, "blend_width"),
])
def test_bad_input_is_refused(arm, labels, options, message):
    V, F, frames, _ = arm
    with pytest.raises(ValueError, match=message):
        skeleton_from_labels(F, frames, labels(len(F)), **options)


def test_bad_frames_are_refused(arm):
    V, F, frames, _ = arm
    labels = np.zeros(len(F), np.int32)
    bad = frames.copy()
    bad[2, 7, 1] = np.nan
    with pytest.raises(ValueError):
        skeleton_from_labels(F, bad, labels)
    with pytest.raises(ValueError, match="reference_frame"):
        skeleton_from_labels(F, frames, labels, reference_frame=len(frames))
    with pytest.raises(ValueError, match="vertices"):
        skeleton_from_labels(F, frames[:, :-3], labels)
