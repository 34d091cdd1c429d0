"""The stage bindings segmentation_level_loops / segmentation_label_loops (used by
bench/loop_score_experiment.py to rebuild the last step of segment())."""

import numpy as np
import pytest

from meshseg import _native
from meshseg.segmentation import Segmenter
from shapes import waisted_tube


@pytest.fixture(scope="module")
def tube():
    V, F, _ = waisted_tube()
    return V, F, Segmenter(V, F).H


def loop_mean_h(V, edges, H, loop):
    index = {(int(a), int(b)): i for i, (a, b) in enumerate(edges)}
    e = [index[(min(a, b), max(a, b))] for a, b in zip(loop, np.roll(loop, -1))]
    length = np.linalg.norm(V[edges[e, 0]] - V[edges[e, 1]], axis=1)
    return float((H[e] * length).sum() / length.sum())


def test_levels_and_labels_rebuild_segment(tube):
    V, F, H = tube
    edges = _native.mesh_edges(V, F)
    levels = []
    for t in _native.segmentation_level_thresholds({}):
        closed = [np.asarray(l) for l in _native.segmentation_level_loops(V, F, H, t, {})]
        ranked = sorted(closed, key=lambda l: -loop_mean_h(V, edges, H, l))  # stable, as in C++
        levels.append((closed, _native.segmentation_label_loops(V, F, H, ranked, {})))
    reference = _native.segment(V, F, H, {}, [])
    evidence = [out["boundary_evidence"] for _, out in levels]
    # the level segment() kept (levels of this symmetric tube tie to the last bit)
    best = int(np.argmin(np.abs(np.array(_native.segmentation_level_thresholds({})) -
                                reference["threshold"])))
    assert evidence[best] >= max(evidence) - 1e-12
    loops = [np.asarray(l) for l in levels[best][1]["boundary_loops"]]
    strong = [l for k, (closed, _) in enumerate(levels) if k != best for l in closed
              if loop_mean_h(V, edges, H, l) >= 0.1]
    strong.sort(key=lambda l: -loop_mean_h(V, edges, H, l))
    rebuilt = _native.segmentation_label_loops(V, F, H, loops + strong, {})
    assert rebuilt["num_segments"] == reference["num_segments"] == 2
    # the same partition (ids of equal-area segments may differ)
    pairs = set(zip(rebuilt["face_labels"].tolist(), reference["face_labels"].tolist()))
    assert len(pairs) == 2


def test_label_loops_without_loops_is_one_segment(tube):
    V, F, H = tube
    out = _native.segmentation_label_loops(V, F, H, [], {})
    assert out["num_segments"] == 1 and out["boundary_evidence"] == 0
    assert not out["boundary_loops"]


def test_stage_bindings_refuse_bad_input(tube):
    V, F, H = tube
    with pytest.raises(ValueError):
        _native.segmentation_level_loops(V, F, H[:-1], 0.0, {})
    with pytest.raises(ValueError):
        _native.segmentation_label_loops(V, F, H, [[0, len(V) - 1, 5]], {})
    with pytest.raises(ValueError):
        _native.segmentation_level_loops(V, F, H, float("nan"), {})
    with pytest.raises(ValueError):
        _native.segmentation_label_loops(V, F, H, [], {"no_such_option": 1})
