"""The shared pieces of the add-on layer, without Blender: the one vertex compaction, the
polygon vote, the nearest-vertex lookup and the timer."""

import numpy as np
import pytest

from meshseg.polygons import (compact_triangles, nearest_vertices, polygon_labels_by_area,
                              triangle_areas)
from meshseg.progress import Stopwatch, timed
from test_polygons import polygon_mesh


def two_quads_and_a_loose_vertex():
    V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0), (2, 1, 0), (5, 5, 5)]
    # vertex 6 is in no polygon
    return polygon_mesh(V, [[0, 1, 2, 3], [1, 4, 5, 2]])


def test_compaction_keeps_the_used_vertices_in_order():
    mesh = two_quads_and_a_loose_vertex()
    compact = compact_triangles(mesh)
    assert compact.used.tolist() == [0, 1, 2, 3, 4, 5]
    assert compact.loose.tolist() == [6]
    assert compact.index.tolist() == [0, 1, 2, 3, 4, 5, -1]
    assert compact.F.dtype == np.int32
    assert np.array_equal(compact.V[compact.F], mesh.V[mesh.triangles])


def test_polygon_takes_the_label_of_most_area():
    mesh = two_quads_and_a_loose_vertex()
    compact = compact_triangles(mesh)
    areas = triangle_areas(compact.V, compact.F)
    # Each quad is two triangles of equal area: a tie goes to the lower label.
    labels = polygon_labels_by_area(mesh, np.array([3, 1, 2, 2]), areas)
    assert labels.tolist() == [1, 2]
    weighted = polygon_labels_by_area(mesh, np.array([3, 1, 2, 2]), areas * [2, 1, 1, 1])
    assert weighted.tolist() == [3, 2]


def test_nearest_vertices_picks_among_the_candidates():
    V = np.array([[0, 0, 0], [1, 0, 0], [10, 0, 0], [0.9, 0, 0], [9, 0, 0]], float)
    assert nearest_vertices(V, np.array([3, 4]), np.array([0, 1, 2])).tolist() == [1, 2]


def test_stopwatch_and_timed():
    timer = Stopwatch()
    first = timer.seconds()
    assert 0.0 <= first <= timer.seconds()
    assert timer.restart() >= first and timer.seconds() < 1.0
    seconds = {}
    with timed(seconds, "work"):
        pass
    with pytest.raises(RuntimeError):
        with timed(seconds, "work"):
            raise RuntimeError("the time is still counted")
    assert set(seconds) == {"work"} and seconds["work"] >= 0.0
