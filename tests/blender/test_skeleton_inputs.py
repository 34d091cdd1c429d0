"""Extract Skeleton on bad and unusual inputs: a clear report and the scene unchanged for what
cannot be rigged (not a mesh, empty, static, vertex count changing over the frames, a Mesh Cache
of another point count); loose parts, quads and n-gons are rigged. And the Mesh Cache modifier
(PC2) as the source of the motion gives the rig that the same motion as shape keys gives."""

import bpy
import numpy as np
import pytest

from addon_helpers import empty_scene, make_active, new_mesh_object, open_sample, segment_membership, snapshot
from skeleton_helpers import (FRAMES, STEP, cache_copy, evaluated_positions, extract, rig_objects,
                              rms_percent, shape_key_frames)


# Every test here runs with the add-on enabled (conftest.meshseg_addon).
pytestmark = pytest.mark.usefixtures("meshseg_addon")


def refused(message, **options):
    before = snapshot()
    with pytest.raises(RuntimeError, match=message):
        extract(**options)
    assert snapshot() == before


def bending_cylinder_frames(V, frames=24, axis_height=0.0):
    """Positions of V bent about the x axis above axis_height, angle growing over the frames."""
    out = []
    for k in range(frames):
        angle = np.radians(60.0) * k / (frames - 1)
        c, s = np.cos(angle), np.sin(angle)
        P = V.copy()
        above = V[:, 2] > axis_height
        y, z = V[above, 1], V[above, 2] - axis_height
        P[above, 1] = c * y - s * z
        P[above, 2] = s * y + c * z + axis_height
        out.append(P)
    return np.array(out)


# ---- refused, scene unchanged ----------------------------------------------------------------

def test_not_a_mesh_and_edit_mode():
    empty_scene()
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    bpy.context.scene.collection.objects.link(camera)
    make_active(camera)
    refused("active object must be a mesh")
    obj = open_sample("bending_tube")
    bpy.ops.object.mode_set(mode='EDIT')
    with pytest.raises(RuntimeError, match="Object Mode"):
        extract()
    bpy.ops.object.mode_set(mode='OBJECT')


def test_empty_mesh_and_mesh_without_faces():
    empty_scene()
    new_mesh_object("empty", [], [])
    refused("empty mesh")
    new_mesh_object("points", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [])
    refused("no faces")


def test_static_mesh_is_refused():
    open_sample("static_teddy")
    refused("does not move")


def test_bad_frame_range():
    open_sample("bending_tube")
    refused("empty", frame_start=10, frame_end=5)
    refused("at least two frames", frame_start=3, frame_end=3)


def test_vertex_count_changing_over_the_frames():
    """A Build modifier drops faces (and their vertices) as the frames go by."""
    obj = open_sample("bending_tube")
    build = obj.modifiers.new("build", 'BUILD')
    build.frame_start, build.frame_duration = 1, 20
    refused("vertex count|topology")
    obj.modifiers.remove(build)
    # A geometry-nodes modifier that deletes geometry on later frames only.
    tree = bpy.data.node_groups.new("drop_half", 'GeometryNodeTree')
    if hasattr(tree, "interface"):  # Blender 4.0+: the group's sockets are its interface
        tree.interface.new_socket("Geometry", in_out='INPUT', socket_type='NodeSocketGeometry')
        tree.interface.new_socket("Geometry", in_out='OUTPUT', socket_type='NodeSocketGeometry')
    else:
        tree.inputs.new('NodeSocketGeometry', "Geometry")
        tree.outputs.new('NodeSocketGeometry', "Geometry")
    group_in, group_out = tree.nodes.new('NodeGroupInput'), tree.nodes.new('NodeGroupOutput')
    delete = tree.nodes.new('GeometryNodeDeleteGeometry')
    position = tree.nodes.new('GeometryNodeInputPosition')
    separate = tree.nodes.new('ShaderNodeSeparateXYZ')
    frame = tree.nodes.new('GeometryNodeInputSceneTime')
    compare = tree.nodes.new('FunctionNodeCompare')
    compare.data_type, compare.operation = 'FLOAT', 'GREATER_THAN'
    less = tree.nodes.new('FunctionNodeCompare')
    less.data_type, less.operation = 'FLOAT', 'GREATER_THAN'
    both = tree.nodes.new('FunctionNodeBooleanMath')
    both.operation = 'AND'
    links = tree.links
    links.new(group_in.outputs[0], delete.inputs["Geometry"])
    links.new(position.outputs[0], separate.inputs[0])
    links.new(separate.outputs[2], compare.inputs[0])  # z > 1
    compare.inputs[1].default_value = 1.0
    links.new(frame.outputs["Frame"], less.inputs[0])  # frame > 5
    less.inputs[1].default_value = 5.0
    links.new(compare.outputs[0], both.inputs[0])
    links.new(less.outputs[0], both.inputs[1])
    links.new(both.outputs[0], delete.inputs["Selection"])
    links.new(delete.outputs[0], group_out.inputs[0])
    nodes = obj.modifiers.new("drop", 'NODES')
    nodes.node_group = tree
    bpy.context.scene.frame_set(1)
    assert len(obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data.vertices) == len(obj.data.vertices)
    refused("vertex count of 'tube' changes over the frames")


def test_mesh_cache_with_another_point_count(tmp_path):
    obj = open_sample("bending_tube")
    frames = shape_key_frames(obj, range(1, 6))
    cached = cache_copy(obj, tmp_path / "short.pc2", frames[:, :-10])
    refused("does not match its Mesh Cache")
    assert cached.name in bpy.data.objects


# ---- rigged ----------------------------------------------------------------------------------

def test_loose_parts_quads_and_ngons(tmp_path):
    """Two separate cylinders (quads, n-gon caps), each bending, driven by a Mesh Cache: one
    root per part, every vertex in one segment group, a loose vertex follows its neighbour."""
    empty_scene()
    vertices, faces = [], []
    around, rings = 16, 17
    for x in (0.0, 1.5):
        base = len(vertices)
        for ring in range(rings):
            z = -1.0 + 2.0 * ring / (rings - 1)
            vertices += [(x + 0.2 * np.cos(t), 0.2 * np.sin(t), z)
                         for t in np.linspace(0, 2 * np.pi, around, endpoint=False)]
        for ring in range(rings - 1):
            for i in range(around):
                a0, a1 = base + ring * around + i, base + ring * around + (i + 1) % around
                faces.append((a0, a1, a1 + around, a0 + around))
        faces.append(tuple(base + i for i in reversed(range(around))))  # n-gon caps
        faces.append(tuple(base + (rings - 1) * around + i for i in range(around)))
    obj = new_mesh_object("two_parts", vertices, faces)
    mesh = obj.data
    mesh.vertices.add(1)
    mesh.vertices[-1].co = (0.0, 0.0, 1.05)  # loose, above the first cylinder's top
    mesh.update()
    sides = [p.loop_total for p in mesh.polygons]
    assert 4 in sides and 16 in sides
    V = np.array([v.co for v in mesh.vertices])
    cache_copy(obj, tmp_path / "bend.pc2", bending_cylinder_frames(V))
    bpy.data.objects.remove(obj)
    source = bpy.context.active_object
    assert extract(frame_start=1, frame_end=24, step=6) == {'FINISHED'}
    rig, copy = rig_objects(source.name)
    assert sum(b.parent is None for b in rig.data.bones) >= 2  # a root per part
    member, _ = segment_membership(copy)
    assert np.all(member.sum(axis=1) == 1)
    assert "loose vertex" in source.meshseg_result.skeleton_warnings
    # The loose vertex at the top follows the top of its cylinder.
    top = np.flatnonzero((V[:-1, 2] > 0.9) & (V[:-1, 0] < 0.5))
    assert member[-1].argmax() in set(member[top].argmax(axis=1))


def test_mesh_cache_motion_gives_the_shape_key_rig(tmp_path):
    """The tube's shape-key motion written to a PC2 and played by a Mesh Cache modifier on a
    copy without shape keys: the same segments, bones and error."""
    obj = open_sample("bending_tube")
    frames = shape_key_frames(obj)
    assert extract() == {'FINISHED'}
    by_keys = obj.meshseg_result
    keys_summary = (by_keys.skeleton_segments, by_keys.num_bones, by_keys.error_percent)
    obj.hide_set(False)
    cached = cache_copy(obj, tmp_path / "tube.pc2", frames)
    assert np.allclose(evaluated_positions(cached, 7), frames[6], atol=1e-5)
    assert extract() == {'FINISHED'}
    summary = cached.meshseg_result
    assert (summary.skeleton_segments, summary.num_bones) == keys_summary[:2]
    assert summary.error_percent == pytest.approx(keys_summary[2], rel=1e-3, abs=1e-4)
    rig, copy = rig_objects(cached.name)
    diagonal = np.linalg.norm(np.ptp(frames[0], axis=0))
    rigged = np.array([evaluated_positions(copy, f) for f in range(FRAMES[0], FRAMES[1] + 1)])
    assert rms_percent(rigged, frames[FRAMES[0] - 1:FRAMES[1]], diagonal) <= 1.02 * summary.error_percent + 1e-3
