"""The learned score of the loops added from other levels (segmentation_added_loop_score,
native/src/loop_score.cpp) and the option that turns it off (score_added_loops)."""

import numpy as np
import pytest

from meshseg import _native
from meshseg.segmentation import Segmenter
from shapes import waisted_tube

DROP_AT = 0.6  # kAddedLoopMaxHurtProbability


def ring_score(waist, h=0.2, scale=1.0):
    V, F, ring = waisted_tube(waist=waist)
    H = np.full(len(_native.mesh_edges(V, F)), h)
    return V, F, ring, _native.segmentation_added_loop_score(scale * V, F, H, ring.tolist())


def test_features_of_a_crease_ring():
    V, F, ring, out = ring_score(0.45)
    mean_h, min_h, max_h, log_length, dihedral = out["features"]
    assert mean_h == pytest.approx(0.2) and min_h == pytest.approx(0.2) and max_h == pytest.approx(0.2)
    # length over sqrt(area), both on the mesh as given
    length = np.linalg.norm(V[ring] - V[np.roll(ring, -1)], axis=1).sum()
    cross = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    area = 0.5 * np.linalg.norm(cross, axis=1).sum()
    assert log_length == pytest.approx(np.log(length / np.sqrt(area)), rel=1e-9)
    # the waist is a concave crease: negative signed dihedral angle, as the convex filter reads it
    assert dihedral < -0.5


def test_score_keeps_a_concave_crease_and_drops_a_convex_bulge():
    # A wrong sign of the dihedral feature (concave read as convex) swaps the two.
    *_, concave = ring_score(0.45)
    *_, convex = ring_score(-0.45)
    assert concave["hurt_probability"] < 0.05 < DROP_AT
    assert convex["hurt_probability"] > 0.9 > DROP_AT
    # a weaker crease is still kept, a weaker bulge still dropped
    assert ring_score(0.2)[3]["hurt_probability"] < DROP_AT <= ring_score(-0.2, h=0.12)[3]["hurt_probability"]


def test_score_does_not_depend_on_scale_or_h_elsewhere():
    *_, reference = ring_score(0.45)
    *_, scaled = ring_score(0.45, scale=250.0)
    assert scaled["hurt_probability"] == pytest.approx(reference["hurt_probability"], rel=1e-9)
    V, F, ring = waisted_tube(waist=0.45)
    H = np.full(len(_native.mesh_edges(V, F)), 0.2)
    H[:10] = -1.0  # edges off the ring
    edges = _native.mesh_edges(V, F)
    on_ring = set(zip(np.minimum(ring, np.roll(ring, -1)).tolist(), np.maximum(ring, np.roll(ring, -1)).tolist()))
    assert not any((int(a), int(b)) in on_ring for a, b in edges[:10])
    out = _native.segmentation_added_loop_score(V, F, H, ring.tolist())
    assert out["hurt_probability"] == pytest.approx(reference["hurt_probability"], rel=1e-12)


def test_score_refuses_bad_input():
    V, F, ring = waisted_tube()
    H = np.zeros(len(_native.mesh_edges(V, F)))
    with pytest.raises(ValueError):
        _native.segmentation_added_loop_score(V, F, H[:-1], ring.tolist())
    with pytest.raises(ValueError):
        _native.segmentation_added_loop_score(V, F, H, [0, 1, 2 * len(V)])
    bad = H.copy()
    bad[0] = np.nan
    with pytest.raises(ValueError):
        _native.segmentation_added_loop_score(V, F, bad, ring.tolist())


def test_option_turns_the_score_off():
    assert _native.segmentation_option_defaults()["score_added_loops"] is True
    V, F, _ = waisted_tube()
    H = Segmenter(V, F).H
    on = _native.segment(V, F, H, {}, [])
    off = _native.segment(V, F, H, {"score_added_loops": False}, [])
    # the waist ring is no added loop the score drops: both cut the tube in two
    assert on["num_segments"] == off["num_segments"] == 2
    assert on["added_loops"] <= off["added_loops"]
