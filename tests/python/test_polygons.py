"""Polygon meshes as an editor stores them: quads and n-gons triangulated by the caller, loose
vertices and edges; labels mapped back per polygon and per vertex."""

import numpy as np
import pytest

from meshseg.polygons import PolygonMesh, connected_components, segment_polygon_mesh, triangle_areas


def waisted_tube(rings=60, around=24, length=4.0):
    """Closed tube of quads along z with two narrow waists, capped by two n-gons. Returns
    (V, polygons as lists of vertex indices)."""
    z = np.linspace(0.0, length, rings)
    radius = 0.5 - 0.3 * np.exp(-((z - length / 3) / 0.15) ** 2) - 0.3 * np.exp(-((z - 2 * length / 3) / 0.15) ** 2)
    angle = 2 * np.pi * np.arange(around) / around
    V = np.array([(r * np.cos(a), r * np.sin(a), h) for h, r in zip(z, radius) for a in angle])
    polygons = []
    for i in range(rings - 1):
        for k in range(around):
            a, b = i * around + k, i * around + (k + 1) % around
            polygons.append([a, b, b + around, a + around])
    polygons.append(list(range(around))[::-1])
    polygons.append(list(range((rings - 1) * around, rings * around)))
    return V, polygons


def polygon_mesh(V, polygons, extra_edges=()):
    """Fan triangulation and corner arrays, as Blender's loop triangles and loops give them."""
    triangles, owner, loop_vertex, loop_polygon, edges = [], [], [], [], set()
    for p, poly in enumerate(polygons):
        for k in range(1, len(poly) - 1):
            triangles.append((poly[0], poly[k], poly[k + 1]))
            owner.append(p)
        for k, v in enumerate(poly):
            loop_vertex.append(v)
            loop_polygon.append(p)
            w = poly[(k + 1) % len(poly)]
            edges.add((min(v, w), max(v, w)))
    edges = sorted(edges) + [tuple(e) for e in extra_edges]
    return PolygonMesh(np.asarray(V, dtype=np.float64), np.array(triangles, dtype=np.int32),
                       np.array(owner, dtype=np.int32), len(polygons),
                       np.array(loop_vertex, dtype=np.int32), np.array(loop_polygon, dtype=np.int32),
                       np.array(edges, dtype=np.int32).reshape(-1, 2))


@pytest.fixture(scope="module")
def tube():
    V, polygons = waisted_tube()
    mesh = polygon_mesh(V, polygons)
    return mesh, polygons, segment_polygon_mesh(mesh)


def test_quads_and_ngons_map_back_to_polygons(tube):
    mesh, polygons, result = tube
    assert result.num_segments >= 2  # the waists are cut
    assert result.polygon_labels.shape == (mesh.num_polygons,)
    assert set(np.unique(result.polygon_labels)) == set(range(result.num_segments))
    assert np.all((result.vertex_labels >= 0) & (result.vertex_labels < result.num_segments))
    assert len(result.loose_vertices) == 0


def test_vertex_takes_segment_of_most_polygon_area(tube):
    mesh, polygons, result = tube
    area = np.bincount(mesh.triangle_polygon, weights=triangle_areas(mesh.V, mesh.triangles))
    for v in range(0, len(mesh.V), 7):
        share = np.zeros(result.num_segments)
        for p, poly in enumerate(polygons):
            if v in poly:
                share[result.polygon_labels[p]] += area[p]
        assert result.vertex_labels[v] == np.argmax(share)


def test_boundary_edges_separate_segments(tube):
    mesh, polygons, result = tube
    edge_labels = {}
    for p, poly in enumerate(polygons):
        for k, v in enumerate(poly):
            w = poly[(k + 1) % len(poly)]
            edge_labels.setdefault((min(v, w), max(v, w)), set()).add(result.polygon_labels[p])
    expected = np.array([len(edge_labels[tuple(e)]) > 1 for e in mesh.edges])
    assert np.array_equal(result.boundary_edges, expected)
    assert expected.sum() > 0


def test_loose_vertices_join_nearest_segment():
    V, polygons = waisted_tube()
    far_end = len(V) - 1  # a vertex of the last ring
    loose = np.array([V[far_end] + [0.0, 0.0, 0.3], [0.0, 0.0, -0.3]])
    mesh = polygon_mesh(np.vstack([V, loose]), polygons, extra_edges=[(len(V), len(V) + 1)])
    result = segment_polygon_mesh(mesh, user_edge_regions=[[len(mesh.edges) - 1]])
    assert list(result.loose_vertices) == [len(V), len(V) + 1]
    assert result.vertex_labels[len(V)] == result.vertex_labels[far_end]
    assert result.vertex_labels[len(V) + 1] == result.vertex_labels[0]
    assert any("interest edge(s) in no face" in w for w in result.warnings)
    assert any("2 loose vertex(es)" in w for w in result.warnings)
    assert not result.boundary_edges[-1]


def test_user_region_of_polygon_edges_is_used():
    V, polygons = waisted_tube()
    mesh = polygon_mesh(V, polygons)
    # A ring of edges half way along the middle part: a cut no waist explains.
    ring = 30 * 24
    wanted = {(ring + k, ring + (k + 1) % 24) for k in range(24)}
    region = [i for i, (a, b) in enumerate(mesh.edges) if (a, b) in wanted or (b, a) in wanted]
    assert len(region) == 24
    # Without the snake the painted loop is the boundary as drawn (the snake may move it).
    plain = segment_polygon_mesh(mesh, use_snake=False)
    painted = segment_polygon_mesh(mesh, user_edge_regions=[region], use_snake=False)
    assert painted.num_segments == plain.num_segments + 1
    assert painted.boundary_edges[region].all()


def test_no_faces_is_a_value_error():
    mesh = PolygonMesh(np.zeros((3, 3)), np.zeros((0, 3), dtype=np.int32), np.zeros(0, dtype=np.int32),
                       0, np.zeros(0, dtype=np.int32), np.zeros(0, dtype=np.int32),
                       np.array([[0, 1]], dtype=np.int32))
    with pytest.raises(ValueError, match="no faces"):
        segment_polygon_mesh(mesh)


def test_stage_callback_can_cancel():
    from meshseg.polygons import Cancelled

    V, polygons = waisted_tube(rings=20)
    stages = []

    def on_stage(name):
        stages.append(name)
        if name == "segmentation":
            raise Cancelled()

    with pytest.raises(Cancelled):
        segment_polygon_mesh(polygon_mesh(V, polygons), on_stage=on_stage)
    assert stages == ["features", "segmentation"]


def test_connected_components_name_each_part_by_its_smallest_node():
    # Two chains linked out of order and a node with no link.
    parts = connected_components([7, 3, 5, 9, 1, 4], [(9, 5), (7, 3), (5, 1), (3, 7)])
    assert parts == {7: 3, 3: 3, 5: 1, 9: 1, 1: 1, 4: 4}
