"""Fixing a result by hand (fix_result.py): Merge Segments, Split Segment at a painted edge
loop, Refit Rig from the segments without the boundary function. On a tube that bends at two
known joints (a Mesh Cache plays its motion), segmented by hand as a user would leave it; and
on the waving arm sample after Extract Skeleton. Every refusal leaves the scene as it was."""

import bpy
import numpy as np
import pytest

from addon_helpers import addon_names, empty_scene, make_active, new_mesh_object, open_sample, \
    polygon_segment_index, segment_membership, snapshot
from skeleton_helpers import FRAMES, STEP, cache_copy, extract, rig_objects

pytestmark = pytest.mark.usefixtures("meshseg_addon")

AROUND, RINGS, LENGTH = 16, 31, 3.0
JOINTS = (-0.5, 0.5)  # z of the two joints


def tube_frames(V, frames=12):
    """The tube bent about x at both joints, the upper joint's part on top of the lower's."""
    out = []
    for k in range(frames):
        a, b = np.radians(50.0) * k / (frames - 1), np.radians(-40.0) * k / (frames - 1)
        P = V.copy()
        for z0, angle in ((JOINTS[1], b), (JOINTS[0], a)):
            c, s = np.cos(angle), np.sin(angle)
            above = V[:, 2] > z0 + 1e-6
            y, z = P[above, 1], P[above, 2] - z0
            P[above, 1], P[above, 2] = c * y - s * z, s * y + c * z + z0
        out.append(P)
    return np.array(out)


def ring_z(ring):
    return -LENGTH / 2 + LENGTH * ring / (RINGS - 1)


def segmented_tube(tmp_path, cuts):
    """The quad tube (n-gon caps) with its motion in a Mesh Cache, segmented by hand along the
    rings at z = cuts (as Segment Mesh writes segments), in an empty scene. Returns it."""
    empty_scene()
    vertices = [(0.4 * np.cos(2 * np.pi * i / AROUND), 0.4 * np.sin(2 * np.pi * i / AROUND),
                 ring_z(r)) for r in range(RINGS) for i in range(AROUND)]
    faces = [(r * AROUND + i, r * AROUND + (i + 1) % AROUND, (r + 1) * AROUND + (i + 1) % AROUND,
              (r + 1) * AROUND + i) for r in range(RINGS - 1) for i in range(AROUND)]
    faces.append(tuple(reversed(range(AROUND))))
    faces.append(tuple((RINGS - 1) * AROUND + i for i in range(AROUND)))
    obj = new_mesh_object("tube", vertices, faces)
    V = np.array(vertices)
    cache_copy(obj, tmp_path / "tube.pc2", tube_frames(V))
    bpy.data.objects.remove(obj)
    source = bpy.context.active_object
    source.name = "tube"
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 12
    scene.frame_set(1)
    write_cuts(source, cuts)
    return source


def write_cuts(obj, cuts):
    fix_result = addon_names("meshseg.blender", "fix_result")

    mesh = obj.data
    centre = np.array([p.center[2] for p in mesh.polygons])
    polygon_labels = np.searchsorted(np.sort(cuts), centre)
    V = np.array([v.co for v in mesh.vertices])
    vertex_labels = np.searchsorted(np.sort(cuts), V[:, 2] - 1e-6)  # a cut ring: the part below
    fix_result.write_segments(obj, vertex_labels, polygon_labels)


def paint_ring(obj, z, around=AROUND):
    """An interest region on the first `around` edges of the ring at height z."""
    mesh_io = addon_names("meshseg.blender", "mesh_io")

    mesh = obj.data
    V = np.array([v.co for v in mesh.vertices])
    on = np.abs(V[:, 2] - z) < 1e-5
    edges = np.array([tuple(e.vertices) for e in mesh.edges])
    ring = np.flatnonzero(on[edges[:, 0]] & on[edges[:, 1]])[:around]
    mask = np.zeros(len(mesh.edges), dtype=bool)
    mask[ring] = True
    return mesh_io.add_interest_region(mesh, mask)


def segment_of_vertices(obj):
    member, names = segment_membership(obj)
    assert np.all(member.sum(axis=1) == 1)  # every vertex in exactly one segment
    return member.argmax(axis=1), names


def bone_heads_and_tails(rig):
    return [np.array(b.head_local) for b in rig.data.bones] + \
        [np.array(b.tail_local) for b in rig.data.bones]


def refused(operator, message, **options):
    before = snapshot()
    with pytest.raises(RuntimeError, match=message):
        operator(**options)
    assert snapshot() == before


# ---- merge and split ------------------------------------------------------------------------

def test_split_at_the_painted_loop_then_refit_finds_the_missing_joint(tmp_path, monkeypatch):
    features, native = addon_names("meshseg", "features", "_native")

    source = segmented_tube(tmp_path, [JOINTS[0]])  # the upper joint missed: two segments
    assert bpy.ops.meshseg.refit_rig(use_scene_range=True) == {'FINISHED'}
    rig, copy = rig_objects("tube")
    two = copy.meshseg_result.error_percent
    assert len(rig.data.bones) == 2 + 1  # and the non-deforming root
    # Paint the ring at the missed joint on the rigged copy and split there.
    make_active(copy)
    assert paint_ring(copy, JOINTS[1]) == 1
    assert bpy.ops.meshseg.split_segment() == {'FINISHED'}
    labels, names = segment_of_vertices(copy)
    assert len(names) == 3
    V = np.array([v.co for v in copy.data.vertices])
    # Above the loop one segment, between the cuts another.
    assert len(set(labels[V[:, 2] > JOINTS[1] + 1e-6])) == 1
    assert len(set(labels[(V[:, 2] > JOINTS[0] + 1e-6) & (V[:, 2] < JOINTS[1] - 1e-6)])) == 1
    assert labels[np.argmax(V[:, 2])] != labels[np.argmin(np.abs(V[:, 2]))]
    polygons = polygon_segment_index(copy.data)
    assert sorted(set(polygons.tolist())) == [0, 1, 2]
    # Refit without any boundary function: features and H would fail here.

    def refuse(*args, **kwargs):
        raise AssertionError("Refit Rig computed features or the boundary function")

    monkeypatch.setattr(features, "edge_features", refuse)
    monkeypatch.setattr(native, "frame_boundary_functions", refuse)
    monkeypatch.setattr(native, "FrameBoundaryEvaluator", refuse)
    assert bpy.ops.meshseg.refit_rig(use_scene_range=True) == {'FINISHED'}
    rig, copy = rig_objects("tube")
    assert bpy.context.active_object == copy
    # Three deforming bones and the non-deforming "root" that carries them.
    assert len(rig.data.bones) == 4 and copy.meshseg_result.num_bones == 4
    assert sum(b.use_deform for b in rig.data.bones) == 3 and not rig.data.bones["root"].use_deform
    assert copy.meshseg_result.error_percent < 0.5 * two
    diagonal = np.linalg.norm(np.ptp(V, axis=0))
    ends = bone_heads_and_tails(rig)
    for z in JOINTS:
        assert min(np.linalg.norm(p - [0, 0, z]) for p in ends) < 0.03 * diagonal
    # One rig and one copy: the refit replaced them.
    assert sum(o.name.startswith("tube_rig") for o in bpy.data.objects) == 2
    assert source.meshseg_result.has_skeleton


def test_merge_by_numbers_and_by_selection_in_edit_mode(tmp_path):
    source = segmented_tube(tmp_path, list(JOINTS))
    assert bpy.ops.meshseg.refit_rig(use_scene_range=True) == {'FINISHED'}
    rig, copy = rig_objects("tube")
    three = copy.meshseg_result.error_percent
    labels, _ = segment_of_vertices(copy)
    V = np.array([v.co for v in copy.data.vertices])
    top, middle = labels[np.argmax(V[:, 2])], labels[np.argmin(np.abs(V[:, 2]))]
    # By numbers, in Object Mode.
    assert bpy.ops.meshseg.merge_segments(first=int(top), second=int(middle)) == {'FINISHED'}
    merged, names = segment_of_vertices(copy)
    assert len(names) == 2
    assert len(set(merged[V[:, 2] > JOINTS[0] + 1e-6])) == 1
    assert sorted(set(polygon_segment_index(copy.data).tolist())) == [0, 1]
    assert bpy.ops.meshseg.refit_rig(use_scene_range=True) == {'FINISHED'}
    rig, copy = rig_objects("tube")
    assert len(rig.data.bones) == 2 + 1 and copy.meshseg_result.error_percent > 2 * three
    # By selection in Edit Mode: a face of each segment, and back in Edit Mode after it.
    make_active(copy)
    mesh = copy.data
    polygons = polygon_segment_index(mesh)
    select = np.zeros(len(mesh.polygons), dtype=bool)
    select[np.flatnonzero(polygons == 0)[0]] = select[np.flatnonzero(polygons == 1)[0]] = True
    mesh.polygons.foreach_set("select", select)
    bpy.ops.object.mode_set(mode='EDIT')
    assert bpy.ops.meshseg.merge_segments() == {'FINISHED'}
    assert bpy.context.mode == 'EDIT_MESH'
    bpy.ops.object.mode_set(mode='OBJECT')
    _, names = segment_of_vertices(copy)
    assert len(names) == 1


# ---- refused, scene unchanged ---------------------------------------------------------------

def test_merge_refusals(tmp_path):
    source = segmented_tube(tmp_path, list(JOINTS))
    mesh = source.data
    V = np.array([v.co for v in mesh.vertices])
    merge = bpy.ops.meshseg.merge_segments
    mesh.polygons.foreach_set("select", np.zeros(len(mesh.polygons), dtype=bool))
    mesh.vertices.foreach_set("select", np.zeros(len(mesh.vertices), dtype=bool))
    refused(merge, "selection has nothing")
    mesh.vertices.foreach_set("select", V[:, 2] > 1.0)
    refused(merge, "exactly two segments; the selection has segments 2")
    mesh.vertices.foreach_set("select", np.ones(len(mesh.vertices), dtype=bool))
    refused(merge, "segments 0, 1, 2")
    refused(merge, "do not touch", first=0, second=2)
    refused(merge, "there is no segment 7", first=0, second=7)
    refused(merge, "given twice", first=1, second=1)
    refused(merge, "both segment numbers, or neither", first=1)


def test_split_refusals(tmp_path):
    interest_edges = addon_names("meshseg.blender", "interest_edges")

    source = segmented_tube(tmp_path, [JOINTS[0]])
    split = bpy.ops.meshseg.split_segment
    refused(split, "no edge loop is painted")
    paint_ring(source, JOINTS[0])  # on the border that is already there
    refused(split, "only along segment borders")
    paint_ring(source, 1.0, around=AROUND // 2)  # half a ring: cuts nothing off
    refused(split, "does not cut segment 1 in two")
    refused(split, "no interest region 5", region=5)
    # Two rings, one in each segment, painted as one region.
    interest_edges.clear(bpy.context, source.data)
    mesh = source.data
    V = np.array([v.co for v in mesh.vertices])
    edges = np.array([tuple(e.vertices) for e in mesh.edges])
    mask = np.zeros(len(mesh.edges), dtype=bool)
    for z in (-1.0, 1.0):
        on = np.abs(V[:, 2] - z) < 1e-5
        mask |= on[edges[:, 0]] & on[edges[:, 1]]
    mesh_io = addon_names("meshseg.blender", "mesh_io")

    mesh_io.add_interest_region(mesh, mask)
    refused(split, "runs inside segments 0, 1")


def test_refit_refusals(tmp_path):
    mesh_io = addon_names("meshseg.blender", "mesh_io")

    empty_scene()
    plain = new_mesh_object("plain", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)])
    with pytest.raises(RuntimeError, match="no segments"):
        bpy.ops.meshseg.refit_rig()
    with pytest.raises(RuntimeError, match="no segments"):
        bpy.ops.meshseg.merge_segments(first=0, second=1)
    # Segments but no motion.
    mesh_io.write_segment_groups(plain, np.zeros(3, dtype=np.int64), 1)
    refused(bpy.ops.meshseg.refit_rig, "does not move", use_scene_range=True)
    source = segmented_tube(tmp_path, list(JOINTS))
    group = source.vertex_groups[mesh_io.segment_group_name(2)]
    group.remove([len(source.data.vertices) - 1])
    refused(bpy.ops.meshseg.refit_rig, "1 vertices of 'tube' are in no segment group",
            use_scene_range=True)
    bpy.ops.object.mode_set(mode='EDIT')
    with pytest.raises(RuntimeError, match="Object Mode"):
        bpy.ops.meshseg.refit_rig()
    bpy.ops.object.mode_set(mode='OBJECT')


def test_tooltips_and_undo():
    fix_result = addon_names("meshseg.blender", "fix_result")

    for cls in fix_result.operator_classes:
        assert 'UNDO' in cls.bl_options and 'REGISTER' in cls.bl_options
        assert len(cls.__doc__) > 40
        operator = getattr(bpy.ops.meshseg, cls.bl_idname.split(".")[1])
        for prop in operator.get_rna_type().properties:
            if prop.identifier != "rna_type":
                assert len(prop.description) >= 20, (cls.bl_idname, prop.identifier)


# ---- after Extract Skeleton -------------------------------------------------------------------

def test_refit_after_extract_skeleton_reproduces_the_rig():
    source = open_sample("waving_arm")
    options = dict(use_scene_range=False, frame_start=FRAMES[0], frame_end=FRAMES[1])
    assert extract(step=1) == {'FINISHED'}
    rig, copy = rig_objects(source.name)
    before = copy.meshseg_result.error_percent
    bones = len(rig.data.bones)
    assert bpy.ops.meshseg.refit_rig(**options) == {'FINISHED'}
    rig, copy = rig_objects(source.name)
    # The same segments (nothing merged or cut since): the same bones and error.
    assert len(rig.data.bones) == bones
    assert copy.meshseg_result.error_percent == pytest.approx(before, rel=0.02, abs=1e-3)


def test_panel_shows_the_three_operators(tmp_path):
    from test_addon_panel import draw, labels

    source = segmented_tube(tmp_path, list(JOINTS))
    items = draw("MESHSEG_PT_fix_result")
    assert [item[2] for item in items if item[0] == "operator"] == [
        "meshseg.merge_segments", "meshseg.split_segment", "meshseg.refit_rig"]
    assert "3 segment(s)" in labels(items)
    assert "Paint a loop in Interest Edges to split" in labels(items)
    paint_ring(source, 1.0)
    assert "Paint a loop in Interest Edges to split" not in labels(draw("MESHSEG_PT_fix_result"))
