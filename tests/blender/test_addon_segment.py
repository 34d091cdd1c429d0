"""Segment in headless Blender on the bundled samples (frame 1 of the animated ones): one
vertex group per segment with every vertex in exactly one, the colour attribute agreeing with
the segment of each polygon, the user's data untouched, re-runs replacing only our own data."""

import bpy
import numpy as np
import pytest

from addon_helpers import (ADDON_MODULE, SAMPLE_OBJECTS, addon_names, array, corner_colors_srgb, group_weights,
                           loop_polygons, open_sample, polygon_segment_index, segment_membership, snapshot)

level_thresholds, segmentation_option_defaults = addon_names("meshseg.segmentation", "level_thresholds",
                                                             "segmentation_option_defaults")


# Every test here runs with the add-on enabled (conftest.meshseg_addon).
pytestmark = pytest.mark.usefixtures("meshseg_addon")


def add_user_data(obj):
    """What a user may already have: a vertex group with partial weights, a seam, a colour."""
    group = obj.vertex_groups.new(name="user_group")
    group.add(list(range(0, len(obj.data.vertices), 3)), 0.25, 'REPLACE')
    obj.data.edges[0].use_seam = True
    obj.data.attributes.new("user_color", 'BYTE_COLOR', 'POINT')


def check_segmentation(obj):
    """The invariants of a finished Segment; returns the polygon labels."""
    mesh = obj.data
    summary = obj.meshseg_result
    member, names = segment_membership(obj)
    assert summary.has_segmentation and summary.num_segments == len(names) >= 1
    assert names == [f"meshseg_segment_{k:03d}" for k in range(len(names))]
    # Every vertex in exactly one segment group.
    assert np.all(member.sum(axis=1) == 1)
    vertex_label = member.argmax(axis=1)

    labels = polygon_segment_index(mesh)
    assert set(np.unique(labels)) == set(range(summary.num_segments))
    # A group is empty only for a sliver segment: each of its vertices has more polygon area in
    # a neighbouring segment. Slivers are a handful of polygons.
    polygons_per_segment = np.bincount(labels, minlength=summary.num_segments)
    empty = member.sum(axis=0) == 0
    assert np.all(polygons_per_segment[empty] <= max(8, 0.002 * len(labels)))
    assert member.sum(axis=0).max() > 0.2 * len(mesh.vertices)
    segment_colors = addon_names("meshseg.segmentation", "segment_colors")

    colors = corner_colors_srgb(mesh)
    owner = loop_polygons(mesh)
    assert np.array_equal(colors, segment_colors(summary.num_segments)[labels[owner]].astype(int))
    assert mesh.color_attributes.active_color.name == "meshseg_segments"
    # A vertex whose polygons all lie in one segment is in that segment's group.
    loop_vertex = array(mesh.loops, "vertex_index", np.int32)
    low = np.full(len(mesh.vertices), 1 << 30)
    high = np.full(len(mesh.vertices), -1)
    np.minimum.at(low, loop_vertex, labels[owner])
    np.maximum.at(high, loop_vertex, labels[owner])
    interior = low == high
    assert interior.mean() > 0.5
    assert np.array_equal(vertex_label[interior], low[interior])
    return labels


@pytest.mark.parametrize("sample", sorted(SAMPLE_OBJECTS))
def test_segment_sample(sample):
    obj = open_sample(sample, frame=1)
    add_user_data(obj)
    before = snapshot()[obj.name]
    assert bpy.ops.meshseg.segment() == {'FINISHED'}
    check_segmentation(obj)
    after = snapshot()[obj.name]
    # The user's positions, shape keys, groups, seams and attributes are untouched.
    assert after["co"] == before["co"]
    assert after.get("shape_keys") == before.get("shape_keys")
    assert after["groups"]["user_group"] == before["groups"]["user_group"]
    assert after["seams"] == before["seams"]
    assert after["attributes"]["user_color"] == before["attributes"]["user_color"]
    assert obj.meshseg_result.frame == 1


def test_segments_the_mesh_as_evaluated_at_the_current_frame():
    """Frame 1 of the waving arm is a pose, not the basis: the result is that of the pose."""
    segment_polygon_mesh = addon_names("meshseg.polygons", "segment_polygon_mesh")
    mesh_io = addon_names("meshseg.blender", "mesh_io")

    obj = open_sample("waving_arm", frame=1)
    posed = mesh_io.read_polygon_mesh(bpy.context, obj)
    basis = array(obj.data.vertices, "co", np.float64, 3)
    assert np.abs(posed.V - basis).max() > 0.1  # frame 1 really is deformed
    frame_key = array(obj.data.shape_keys.key_blocks["frame_001"].data, "co", np.float32, 3)
    assert np.abs(posed.V - frame_key).max() < 1e-5
    expected = segment_polygon_mesh(posed)
    bpy.ops.meshseg.segment()
    assert np.array_equal(polygon_segment_index(obj.data), expected.polygon_labels)


def test_quads_and_ngons_are_mapped_back():
    obj = open_sample("bending_tube")
    sizes = set(array(obj.data.polygons, "loop_total", np.int32))
    assert sizes == {4, 32}  # quads and two 32-gon caps
    bpy.ops.meshseg.segment()
    labels = check_segmentation(obj)
    assert len(labels) == len(obj.data.polygons)


def test_rerun_replaces_only_our_own_groups():
    obj = open_sample("walking_quadruped")
    add_user_data(obj)
    obj.vertex_groups.active_index = obj.vertex_groups["user_group"].index
    bpy.ops.meshseg.segment(threshold=-0.1, auto_level=False)
    first = obj.meshseg_result.num_segments
    bpy.ops.meshseg.segment(threshold=0.3, auto_level=False)
    second = obj.meshseg_result.num_segments
    assert first != second
    check_segmentation(obj)
    names = [g.name for g in obj.vertex_groups]
    assert names.count("user_group") == 1
    assert len([n for n in names if n.startswith("meshseg_segment_")]) == second
    assert obj.vertex_groups.active.name == "user_group"
    assert abs(obj.meshseg_result.threshold - 0.3) < 1e-6


def test_auto_level_reports_the_threshold_it_kept():
    obj = open_sample("static_teddy")
    bpy.ops.meshseg.segment(threshold=0.0, auto_level=True)
    kept = obj.meshseg_result.threshold
    tried = level_thresholds(threshold=0.0)
    assert any(abs(kept - t) < 1e-6 for t in tried), kept  # a 32-bit float property
    check_segmentation(obj)



def test_auto_level_reports_the_loops_added_from_other_levels():
    segment_polygon_mesh = addon_names("meshseg.polygons", "segment_polygon_mesh")
    read_polygon_mesh = addon_names("meshseg.blender.mesh_io", "read_polygon_mesh")

    obj = open_sample("walking_quadruped")
    bpy.ops.meshseg.segment(threshold=0.0, auto_level=True)
    direct = segment_polygon_mesh(read_polygon_mesh(bpy.context, obj), threshold=0.0)
    assert direct.added_loops > 0  # its boundaries come from more than one level
    assert obj.meshseg_result.added_loops == direct.added_loops
    assert obj.meshseg_result.num_segments == direct.num_segments
    bpy.ops.meshseg.segment(threshold=0.0, auto_level=False)
    assert obj.meshseg_result.added_loops == 0


def test_seams_on_boundaries_and_user_seams_kept():
    obj = open_sample("static_teddy")
    mesh = obj.data
    mesh.edges[0].use_seam = True
    bpy.ops.meshseg.segment(mark_seams=True)
    labels = polygon_segment_index(mesh)
    # Boundary edges from the polygons on either side.
    edge_labels = {}
    for polygon in mesh.polygons:
        for key in polygon.edge_keys:
            edge_labels.setdefault(key, set()).add(labels[polygon.index])
    boundary = np.array([len(edge_labels[tuple(sorted(e.vertices))]) > 1 for e in mesh.edges])
    seams = array(mesh.edges, "use_seam", bool)
    assert boundary.sum() > 0
    expected = boundary.copy()
    expected[0] = True
    assert np.array_equal(seams, expected)
    # Without seams, a re-run removes ours and keeps the user's.
    bpy.ops.meshseg.segment(mark_seams=False)
    seams = array(mesh.edges, "use_seam", bool)
    assert seams[0] and seams.sum() == 1


def test_invoke_runs_execute_in_background_mode():
    obj = open_sample("static_teddy")
    assert bpy.ops.meshseg.segment('INVOKE_DEFAULT') == {'FINISHED'}
    check_segmentation(obj)


def test_clear_segmentation_removes_only_ours():
    obj = open_sample("static_teddy")
    add_user_data(obj)
    before = snapshot()[obj.name]
    bpy.ops.meshseg.segment(mark_seams=True)
    assert bpy.ops.meshseg.clear_segmentation() == {'FINISHED'}
    after = snapshot()[obj.name]
    assert after["groups"] == before["groups"]
    assert after["seams"] == before["seams"]
    assert after["attributes"] == before["attributes"]


def test_undo_restores_the_scene_and_redo_the_result():
    """Undo works in background mode once an undo step exists. A Python call pushes the
    operator's own undo step only when asked to (third positional argument undo=True), as a
    click in the UI does; without it, an undo would go back past the operator."""
    obj = open_sample("walking_quadruped")
    add_user_data(obj)
    bpy.ops.ed.undo_push(message="before segment")
    before = snapshot()
    assert bpy.ops.meshseg.segment('EXEC_DEFAULT', True, mark_seams=True) == {'FINISHED'}
    assert snapshot() != before
    bpy.ops.ed.undo()
    assert snapshot() == before
    bpy.ops.ed.redo()
    check_segmentation(bpy.data.objects["quadruped"])


def test_user_model_path_and_preference():
    """An explicit model file, and the preference used when the operator names none."""
    DEFAULT_MODEL_PATH = addon_names("meshseg.model", "DEFAULT_MODEL_PATH")

    obj = open_sample("static_teddy")
    bpy.ops.meshseg.segment(model_path=DEFAULT_MODEL_PATH)
    assert obj.meshseg_result.model == "default_boundary_model.json"
    preferences = bpy.context.preferences.addons[ADDON_MODULE].preferences
    preferences.default_model_path = DEFAULT_MODEL_PATH
    try:
        bpy.ops.meshseg.segment()
        assert obj.meshseg_result.model == "default_boundary_model.json"
    finally:
        preferences.default_model_path = ""
    bpy.ops.meshseg.segment()
    assert obj.meshseg_result.model == "shipped model"


def test_deforming_modifier_is_fine_topology_changing_one_refused():
    obj = open_sample("static_teddy")
    obj.modifiers.new("smooth", 'SMOOTH')
    assert bpy.ops.meshseg.segment() == {'FINISHED'}
    bpy.ops.meshseg.clear_segmentation()
    obj.modifiers.new("subsurf", 'SUBSURF')
    before = snapshot()
    with pytest.raises(RuntimeError, match="change its topology"):
        bpy.ops.meshseg.segment()
    assert snapshot() == before
