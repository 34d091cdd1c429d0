"""bench/run_skeleton_quality.py --bends: how far a bone's core bends inside (issue 17 item 1)."""
import os
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from conftest import ROOT

sys.path.insert(0, os.path.join(ROOT, "bench"))
import run_skeleton_quality as q  # noqa: E402


def rotation_z(degrees):
    a = np.radians(degrees)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def bent_tube(degrees, n=40):
    """(2, 2n, 3) frames of a tube along x (rings at x = 0..2): rest, then the half x > 1
    turned by degrees about the z axis through (1, 0, 0), the other half turned by 10 degrees
    about y and moved as a whole (a rigid motion of both halves is no bend)."""
    t = np.linspace(0.0, 2.0, n)
    ring = np.array([[0, np.cos(a), np.sin(a)] for a in np.linspace(0, 2 * np.pi, 4, endpoint=False)])
    rest = np.concatenate([ring * 0.1 + [x, 0, 0] for x in t])
    posed = rest.copy()
    far = rest[:, 0] > 1.0
    posed[far] = (rest[far] - [1, 0, 0]) @ rotation_z(degrees).T + [1, 0, 0]
    a = np.radians(10)
    whole = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    return np.stack([rest, posed @ whole.T + [0.3, -0.2, 0.5]]), far


@pytest.mark.parametrize("degrees", [0.0, 25.0, 60.0])
def test_core_bend_is_the_turn_between_the_two_halves(degrees):
    frames, _ = bent_tube(degrees)
    members = np.arange(frames.shape[1])
    assert q.core_bend(frames, members, np.array([1.0, 0, 0])) == pytest.approx(degrees, abs=0.5)


def test_a_twist_about_the_axis_is_no_bend():
    frames, far = bent_tube(0.0)
    a = np.radians(50)
    twist = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    frames[1] = frames[0]
    frames[1, far] = frames[0, far] @ twist.T  # the far half twisted about the tube's axis
    assert q.core_bend(frames, np.arange(frames.shape[1]), np.array([1.0, 0, 0])) < 0.5


def result_of(weights, labels):
    return SimpleNamespace(weights=weights, vertex_labels=labels, num_segments=2,
                           bone_heads=np.array([[0.0, 0, 0], [1.0, 0, 0]]),
                           bone_tails=np.array([[1.0, 0, 0], [2.0, 0, 0]]))


def test_weights_spread_past_the_joint_bend_the_core_not_the_own_segment():
    frames, far = bent_tube(40.0)
    labels = far.astype(int)  # segment 1 beyond the joint at x = 1
    weights = np.zeros((len(labels), 2))
    weights[:, 0] = 1.0  # bone 0 moves segment 1 too: weights that do not follow the joint
    bends = q.inner_bends(frames, result_of(weights, labels), min_vertices=10)
    assert set(bends) == {0}
    core, own = bends[0]
    assert core == pytest.approx(40.0, abs=0.5) and own < 0.5


def test_weights_that_follow_the_joint_bend_nothing_and_a_missing_joint_bends_both():
    frames, far = bent_tube(40.0)
    labels = far.astype(int)
    weights = np.eye(2)[labels]
    bends = q.inner_bends(frames, result_of(weights, labels), min_vertices=10)
    assert bends[0][0] < 0.5 and bends[1][0] < 0.5
    one = np.zeros_like(labels)  # one segment over the bend: a missing joint
    bends = q.inner_bends(frames, result_of(np.eye(2)[one], one), min_vertices=10)
    assert bends[0][0] == pytest.approx(40.0, abs=0.5) and bends[0][1] == pytest.approx(40.0, abs=0.5)
