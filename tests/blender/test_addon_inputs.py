"""Interest edges (the paintbrush) and bad inputs: every bad input gives a clear report and
leaves the scene exactly as it was."""

import bmesh
import bpy
import numpy as np
import pytest

from addon_helpers import (array, empty_scene, make_active, new_mesh_object, open_sample,
                           polygon_segment_index, segment_membership, snapshot)


# Every test here runs with the add-on enabled (conftest.meshseg_addon).
pytestmark = pytest.mark.usefixtures("meshseg_addon")


def tube_ring_edges(mesh, ring, around=32):
    """Edge indices of ring number `ring` of the bending tube (vertices ring*around...)."""
    low, high = ring * around, (ring + 1) * around
    edges = array(mesh.edges, "vertices", np.int32, 2)
    return np.flatnonzero((edges >= low).all(axis=1) & (edges < high).all(axis=1))


def interest_values(mesh):
    return array(mesh.attributes["meshseg_interest"].data, "value", np.int32)


# ---- interest edges -------------------------------------------------------------------------

def test_add_interest_edges_in_object_and_edit_mode():
    obj = open_sample("bending_tube")
    mesh = obj.data
    first, second = tube_ring_edges(mesh, 20), tube_ring_edges(mesh, 70)
    assert len(first) == len(second) == 32
    selection = np.zeros(len(mesh.edges), dtype=bool)
    selection[first] = True
    mesh.edges.foreach_set("select", selection)
    assert bpy.ops.meshseg.add_interest_edges() == {'FINISHED'}
    attribute = mesh.attributes["meshseg_interest"]
    assert (attribute.domain, attribute.data_type) == ('EDGE', 'INT')
    assert np.array_equal(np.flatnonzero(interest_values(mesh) == 1), first)

    # Edit Mode: the BMesh selection is what counts.
    bpy.ops.object.mode_set(mode='EDIT')
    bm = bmesh.from_edit_mesh(mesh)
    bm.edges.ensure_lookup_table()
    for edge in bm.edges:
        edge.select = False
    for index in second:
        bm.edges[index].select = True
    assert bpy.ops.meshseg.add_interest_edges() == {'FINISHED'}
    bpy.ops.object.mode_set(mode='OBJECT')
    values = interest_values(mesh)
    assert np.array_equal(np.flatnonzero(values == 1), first)
    assert np.array_equal(np.flatnonzero(values == 2), second)


def test_interest_edges_are_used_by_segment_and_can_be_cleared():
    obj = open_sample("bending_tube")
    mesh = obj.data
    bpy.ops.meshseg.segment()
    plain = obj.meshseg_result.num_segments
    selection = np.zeros(len(mesh.edges), dtype=bool)
    selection[tube_ring_edges(mesh, 25)] = True  # a cut across the straight lower half
    mesh.edges.foreach_set("select", selection)
    bpy.ops.meshseg.add_interest_edges()
    bpy.ops.meshseg.segment()
    painted = obj.meshseg_result.num_segments
    assert painted == plain + 1
    # The painted ring separates the rings below it from those above.
    labels = polygon_segment_index(mesh)
    assert labels[20 * 32] != labels[30 * 32]
    bpy.ops.meshseg.segment(use_interest_edges=False)
    assert obj.meshseg_result.num_segments == plain
    assert bpy.ops.meshseg.clear_interest_edges() == {'FINISHED'}
    assert mesh.attributes.get("meshseg_interest") is None
    assert bpy.ops.meshseg.clear_interest_edges() == {'CANCELLED'}  # nothing left to clear


def test_add_interest_edges_without_selection_is_refused():
    obj = open_sample("bending_tube")
    obj.data.edges.foreach_set("select", np.zeros(len(obj.data.edges), dtype=bool))
    before = snapshot()
    with pytest.raises(RuntimeError, match="No edges selected"):
        bpy.ops.meshseg.add_interest_edges()
    assert snapshot() == before


# ---- bad inputs -----------------------------------------------------------------------------

def cube_vertices():
    return [(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]


CUBE_QUADS = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]


def test_not_a_mesh():
    empty_scene()
    new_mesh_object("bystander", cube_vertices(), CUBE_QUADS)
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    bpy.context.scene.collection.objects.link(camera)
    make_active(camera)
    before = snapshot()
    for operator in (bpy.ops.meshseg.segment, bpy.ops.meshseg.add_interest_edges,
                     bpy.ops.meshseg.clear_interest_edges):
        with pytest.raises(RuntimeError, match="active object must be a mesh"):
            operator()
    bpy.context.view_layer.objects.active = None
    with pytest.raises(RuntimeError, match="active object must be a mesh"):
        bpy.ops.meshseg.segment()
    assert snapshot() == before


def test_segment_in_edit_mode_is_refused():
    empty_scene()
    new_mesh_object("cube", cube_vertices(), CUBE_QUADS)
    bpy.ops.object.mode_set(mode='EDIT')
    with pytest.raises(RuntimeError, match="Object Mode"):
        bpy.ops.meshseg.segment()
    bpy.ops.object.mode_set(mode='OBJECT')


@pytest.mark.parametrize("case, vertices, faces, edges, message", [
    ("empty", [], [], [], "empty mesh"),
    ("points", cube_vertices(), [], [], "no faces"),
    ("wire", cube_vertices(), [], [(0, 1), (1, 3)], "no faces"),
])
def test_mesh_without_faces(case, vertices, faces, edges, message):
    empty_scene()
    new_mesh_object(case, vertices, faces, edges)
    before = snapshot()
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.meshseg.segment()
    assert snapshot() == before


def test_non_manifold_mesh_is_refused_with_the_native_message():
    empty_scene()
    # Three triangles on one edge (0, 1): a non-manifold fin.
    vertices = [(0, 0, 0), (1, 0, 0), (0.5, 1, 0), (0.5, -1, 0), (0.5, 0, 1)]
    new_mesh_object("fin", vertices, [(0, 1, 2), (1, 0, 3), (0, 1, 4)])
    before = snapshot()
    with pytest.raises(RuntimeError, match="non-manifold"):
        bpy.ops.meshseg.segment()
    assert snapshot() == before


def test_missing_or_bad_model_file(tmp_path):
    obj = open_sample("static_teddy")
    before = snapshot()
    with pytest.raises(RuntimeError, match="model file not found"):
        bpy.ops.meshseg.segment(model_path=str(tmp_path / "nowhere.json"))
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(RuntimeError, match="corrupt model file"):
        bpy.ops.meshseg.segment(model_path=str(bad))
    assert snapshot() == before
    assert not obj.meshseg_result.has_segmentation


def test_loose_vertices_edges_and_parts():
    """Loose vertices and wire edges join the nearest segment (every vertex in exactly one
    group); separate parts are segmented each."""
    obj = open_sample("static_teddy")
    mesh = obj.data
    n = len(mesh.vertices)
    far = array(mesh.vertices, "co", np.float32, 3)[:, 2].argmax()  # top of the head
    top = mesh.vertices[far].co.copy()
    bm = bmesh.new()
    bm.from_mesh(mesh)
    lone = bm.verts.new((top.x, top.y, top.z + 0.2))
    a, b = bm.verts.new((5.0, 0, 0)), bm.verts.new((5.0, 0, 1.0))
    bm.edges.new((a, b))
    # A second part: a cube beside the teddy.
    cube = [bm.verts.new((x + 3.0, y, z)) for x, y, z in cube_vertices()]
    for quad in CUBE_QUADS:
        bm.faces.new([cube[i] for i in quad])
    bm.to_mesh(mesh)
    bm.free()
    mesh.update()
    assert bpy.ops.meshseg.segment() == {'FINISHED'}
    member, names = segment_membership(obj)
    assert np.all(member.sum(axis=1) == 1)
    label = member.argmax(axis=1)
    assert label[n] == label[far]  # the lone vertex joined the head's segment
    assert label[n + 1] == label[n + 2]
    cube_labels = set(label[n + 3:n + 11])
    assert not cube_labels & set(label[:n])  # the cube is a segment of its own
    assert obj.meshseg_result.num_loose_vertices == 3
    assert "loose vertex" in obj.meshseg_result.warnings
