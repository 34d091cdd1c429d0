"""The learned merge of adjacent segments (native/src/segment_merging.cpp): boundary features,
the greedy merges, and segment()'s option merge_weak_boundaries."""

import numpy as np
import pytest

from meshseg import _native
from shapes import waisted_tube

MERGE_BELOW = 0.45  # kMaxCutProbability


def banded_tube():
    """The waisted tube cut at its concave waist (a true part boundary, H high) and by two flat
    rings at z = +-1 (bands across a smooth cylinder, H low): four segments by z."""
    V, F, _ = waisted_tube(waist=0.45)
    edges = _native.mesh_edges(V, F)
    z = V[:, 2]
    zf = z[F].mean(1)
    labels = np.digitize(zf, [-1.0, 0.0, 1.0]).astype(np.int32)  # 0 .. 3 along z
    H = np.full(len(edges), -0.4)
    ze = z[edges].mean(1)
    H[np.abs(ze) < 0.05] = 0.6  # the waist
    return V, F, H, labels


def test_boundary_features_of_bands_and_the_waist():
    V, F, H, labels = banded_tube()
    out = _native.segmentation_boundaries(V, F, H, labels)
    pairs = out["pairs"].tolist()
    assert pairs == [[0, 1], [1, 2], [2, 3]]
    x = out["features"]
    # the waist (1, 2) carries the high H and is concave; the bands flat with low H
    assert x[1, 0] > 0.3 and x[0, 0] == pytest.approx(-0.4) and x[2, 0] == pytest.approx(-0.4)
    assert x[1, 3] < -0.2 < x[0, 3]
    # an end piece borders one segment, and this boundary is all of its boundary
    assert x[0, 7] == 1 and x[0, 8] == pytest.approx(1.0)
    # a half between the waist and a band borders two, the narrow waist a third of its boundary
    assert x[1, 7] == 2 and 0.25 < x[1, 8] < 0.45
    # the scale of the mesh does not change the features
    scaled = _native.segmentation_boundaries(40.0 * V, F, H, labels)["features"]
    np.testing.assert_allclose(scaled, x, rtol=1e-9, atol=1e-12)


def test_merge_removes_the_bands_and_keeps_the_waist():
    V, F, H, labels = banded_tube()
    probabilities = _native.segmentation_boundaries(V, F, H, labels)["cut_probability"]
    # with the default score, the waist is a cut humans make, the flat bands are not
    assert probabilities[1] > 0.9 and max(probabilities[0], probabilities[2]) < 0.2
    merges = _native.segmentation_boundary_merges(V, F, H, labels, 1.01)
    # weakest first: both bands (the tube is symmetric: either first), then (past any threshold
    # segment() uses) the waist
    assert {tuple(m[:2]) for m in merges[:2]} == {(2, 3), (0, 1)}
    assert tuple(merges[2][:2]) == (0, 2) and len(merges) == 3
    assert [m[2] for m in merges] == sorted(m[2] for m in merges)
    # at segment()'s threshold the bands go and the two halves stay, cut at the waist
    kept = _native.segmentation_boundary_merges(V, F, H, labels, MERGE_BELOW)
    assert {tuple(m[:2]) for m in kept} == {(2, 3), (0, 1)} and len(kept) == 2
    # a boundary scored again after a merge: the waist between the merged halves is still strong
    assert kept[-1][2] < MERGE_BELOW < merges[-1][2]


def test_segment_option():
    assert _native.segmentation_option_defaults()["merge_weak_boundaries"] is True
    V, F, _ = waisted_tube(waist=0.45)
    edges = _native.mesh_edges(V, F)
    z = V[edges].mean(1)[:, 2]
    H = np.where(np.abs(z) < 0.05, 0.6, -0.4)
    on = _native.segment(V, F, H, {}, [])
    off = _native.segment(V, F, H, {"merge_weak_boundaries": False}, [])
    # the waist is a strong cut: the merge keeps it
    assert on["num_segments"] == off["num_segments"] == 2
    np.testing.assert_array_equal(on["face_labels"], off["face_labels"])


def test_bad_input():
    V, F, H, labels = banded_tube()
    with pytest.raises(ValueError):
        _native.segmentation_boundaries(V, F, H[:-1], labels)
    with pytest.raises(ValueError):
        _native.segmentation_boundaries(V, F, H, labels[:-1])
    with pytest.raises(ValueError):
        _native.segmentation_boundaries(V, F, H, np.where(labels == 3, -1, labels))
    with pytest.raises(ValueError):
        _native.segmentation_boundary_merges(V, F, H, labels, 0.5, {"mean": [0.0], "scale": [1.0],
                                                                   "weight": [1.0], "bias": 0.0})


def test_small_segment_bar():
    V, F, H, labels = banded_tube()
    assert _native.segmentation_boundary_merges(V, F, H, labels, 0.0) == []
    # every segment is "small" below 90% of the area; the two middle ones border two segments
    merges = _native.segmentation_boundary_merges(V, F, H, labels, 0.0, small_max_area_fraction=0.9,
                                                  small_min_neighbours=2,
                                                  small_max_cut_probability=1.01)
    assert len(merges) >= 1 and all(m[2] < 1.01 for m in merges)
    # an end piece borders one segment only: with three neighbours asked, nothing merges
    assert _native.segmentation_boundary_merges(V, F, H, labels, 0.0, small_max_area_fraction=0.9,
                                                small_min_neighbours=3,
                                                small_max_cut_probability=1.01) == []
