"""Extract Skeleton in headless Blender on the animated samples: the armature and its bones
agree with the native skeleton, every vertex is in exactly one segment group, the weights are
the native ones, the baked rig alone reproduces the animation within the reported error, the
source object and the user's data are untouched, undo restores the scene."""

import bpy
import numpy as np
import pytest
from mathutils import Vector

from addon_helpers import SAMPLE_OBJECTS, group_weights, open_sample, segment_membership, snapshot
from skeleton_helpers import (FRAMES, evaluated_positions, extract, native_skeleton,
                              rig_objects, rms_percent)

ANIMATED = ("bending_tube", "waving_arm", "walking_quadruped")


# Every test here runs with the add-on enabled (conftest.meshseg_addon).
pytestmark = pytest.mark.usefixtures("meshseg_addon")


def add_user_group(obj):
    group = obj.vertex_groups.new(name="user_group")
    group.add(list(range(0, len(obj.data.vertices), 3)), 0.25, 'REPLACE')


BONE_NAMES = []  # the native result's bone names, set by the test before use


def bone_index(bone):
    return BONE_NAMES.index(bone.name)


def armature_arrays(native):
    """What the armature must hold, bone by bone in BONE_NAMES' order: the deforming bones then
    the non-deforming root bones (each the parent of the root bone it carries): parents,
    heads, tails, rest matrices, roll axes."""
    S = native.num_bones
    parents = np.array(native.bone_parents)
    for r, child in enumerate(native.root_bone_children):
        parents[child] = S + r
    parents = np.concatenate([parents, -np.ones(native.num_root_bones, dtype=int)])
    return (parents, np.concatenate([native.bone_heads, native.root_bone_heads]),
            np.concatenate([native.bone_tails, native.root_bone_tails]),
            np.concatenate([native.rest_matrices(), native.root_bone_rest_matrices]),
            np.concatenate([native.bone_z_axes, native.root_bone_z_axes]))


def bone_parent_indices(rig):
    """Parent per bone, in bone number order (Blender keeps bones in hierarchy order)."""
    bones = sorted(rig.data.bones, key=bone_index)
    return np.array([bone_index(b.parent) if b.parent else -1 for b in bones])


def check_edit_bones(rig, native):
    """Each edit bone's matrix is the result's rest matrix (head, direction, roll), and its roll
    is what Blender's align_roll gives with the result's z axis (a scratch bone, removed)."""
    _, _, _, rest, z_axes = armature_arrays(native)
    view_layer = bpy.context.view_layer
    previous = view_layer.objects.active
    view_layer.objects.active = rig
    with bpy.context.temp_override(active_object=rig, object=rig, edit_object=rig,
                                   selected_objects=[rig]):
        bpy.ops.object.mode_set(mode='EDIT')
        try:
            scratch = rig.data.edit_bones.new("scratch")
            for bone in list(rig.data.edit_bones):
                if bone == scratch:
                    continue
                s = bone_index(bone)
                assert np.allclose(np.array(bone.matrix), rest[s], atol=1e-5), bone.name
                scratch.head, scratch.tail = bone.head, bone.tail
                scratch.align_roll(Vector(z_axes[s]))
                turn = (scratch.roll - bone.roll + np.pi) % (2 * np.pi) - np.pi
                assert abs(turn) < 1e-5, (bone.name, scratch.roll, bone.roll)
            rig.data.edit_bones.remove(scratch)
        finally:
            bpy.ops.object.mode_set(mode='OBJECT')
    view_layer.objects.active = previous
    assert "scratch" not in rig.data.bones
    for bone in rig.data.bones:
        assert np.allclose(np.array(bone.matrix_local), rest[bone_index(bone)], atol=1e-5)


@pytest.mark.parametrize("sample", ANIMATED)
def test_extract_skeleton_on_sample(sample):
    source = open_sample(sample)
    add_user_group(source)
    before = snapshot()[source.name]
    assert extract() == {'FINISHED'}
    rig, copy = rig_objects(source.name)
    assert rig.type == 'ARMATURE' and copy.type == 'MESH'

    # The source: hidden, every piece of its data as it was.
    after = snapshot()[source.name]
    for key in ("co", "groups", "shape_keys", "attributes", "matrix"):
        assert after[key] == before[key], key
    assert source.hide_get() and source.hide_render

    # Bones and hierarchy are the native skeleton's (same input, same options).
    native, positions = native_skeleton(source)
    BONE_NAMES[:] = native.bone_names + native.root_bone_names
    parents, heads, tails, _, _ = armature_arrays(native)
    summary = source.meshseg_result
    # Every deforming bone and, by default, a non-deforming "root" per part that carries it.
    assert native.num_root_bones == len(native.roots) and native.root_bone_names[0] == "root"
    assert summary.has_skeleton and summary.num_bones == len(BONE_NAMES) == len(rig.data.bones)
    assert summary.skeleton_segments == native.num_segments
    assert np.array_equal(bone_parent_indices(rig), parents)
    assert sum(b.parent is None for b in rig.data.bones) == len(native.roots)
    for bone in rig.data.bones:
        assert bone.use_deform == (bone_index(bone) < native.num_bones), bone.name
    # Blender-convention names (bone_names.h), mirrored pairs .L / .R.
    assert sorted(b.name for b in rig.data.bones) == sorted(BONE_NAMES)
    assert len(set(BONE_NAMES)) == len(BONE_NAMES)
    for bone in rig.data.bones:
        s = bone_index(bone)
        assert np.allclose(bone.head_local, heads[s], atol=1e-5)
        assert np.allclose(bone.tail_local, tails[s], atol=1e-5)
        assert bone.length > 0
    check_edit_bones(rig, native)
    assert summary.error_percent == pytest.approx(native.error_percent, rel=1e-4)

    # The rigged copy: the user's group copied unchanged, every vertex in exactly one segment
    # group, the deforming groups carry the native weights, the modifier points at the rig.
    assert group_weights(copy)["user_group"] == before["groups"]["user_group"]
    member, names = segment_membership(copy)
    assert len(names) == native.num_segments
    assert np.all(member.sum(axis=1) == 1)
    assert np.array_equal(member.argmax(axis=1), native.vertex_labels)
    weights = group_weights(copy)
    assert not set(native.root_bone_names) & set(weights)  # a root bone has no group
    for s in range(native.num_bones):
        column = np.zeros(len(copy.data.vertices))
        for vertex, weight in weights[native.bone_names[s]].items():
            column[vertex] = weight
        assert np.allclose(column, native.weights[:, s], atol=2e-5)
    modifiers = [m for m in copy.modifiers]
    assert [(m.type, m.object) for m in modifiers] == [('ARMATURE', rig)]
    assert copy.parent == rig and copy.data.shape_keys is None
    assert np.allclose(np.array(rig.matrix_world), np.array(source.matrix_world))

    # The baked armature alone reproduces the animation within the reported error.
    diagonal = native.bbox_diagonal
    rigged = np.array([evaluated_positions(copy, f) for f in range(FRAMES[0], FRAMES[1] + 1)])
    baked_error = rms_percent(rigged, positions, diagonal)
    assert baked_error <= 1.02 * summary.error_percent + 1e-3, (baked_error, summary.error_percent)
    # At rest (first frame) the copy sits on the source.
    assert rms_percent(rigged[0], positions[0], diagonal) <= 1.02 * native.frame_error_percent[0] + 1e-3


def test_posing_the_root_bone_moves_the_whole_figure():
    source = open_sample("waving_arm")
    assert extract(bake_keys=False, hide_source=False) == {'FINISHED'}
    rig, copy = rig_objects(source.name)
    root = rig.pose.bones["root"]
    assert not root.bone.use_deform and root.parent is None
    carried = [b for b in rig.data.bones if b.parent == root.bone]
    assert len(carried) == 1 and carried[0].use_deform and carried[0].name == "body"
    rest = evaluated_positions(copy, 1)
    # 0.3 along the bone (its local y) and a quarter turn about its local z.
    root.location = (0.0, 0.3, 0.0)
    root.rotation_mode = 'QUATERNION'
    root.rotation_quaternion = (np.cos(np.pi / 8), 0.0, 0.0, np.sin(np.pi / 8))
    bpy.context.view_layer.update()
    moved = evaluated_positions(copy, 1)
    rest_matrix = np.array(root.bone.matrix_local)
    pose = np.array(root.matrix)  # armature space: pose = M @ rest, M rigid
    M = pose @ np.linalg.inv(rest_matrix)
    expected = rest @ M[:3, :3].T + M[:3, 3]
    assert np.abs(moved - rest).max() > 0.1  # it moved
    assert np.allclose(moved, expected, atol=1e-4)  # every vertex rigidly with the root


def test_root_bone_off_gives_the_thesis_tree():
    source = open_sample("bending_tube")
    assert extract(root_bone=False) == {'FINISHED'}
    rig, _ = rig_objects(source.name)
    assert all(b.use_deform for b in rig.data.bones) and "root" in rig.data.bones
    assert len(rig.data.bones) == source.meshseg_result.skeleton_segments
    assert rig.data.bones["root"].parent is None


def test_without_baking_the_rig_stays_at_rest_and_a_rerun_replaces_it():
    source = open_sample("bending_tube")
    assert extract(bake_keys=False, hide_source=False) == {'FINISHED'}
    rig, copy = rig_objects("tube")
    assert rig.animation_data is None or rig.animation_data.action is None
    assert not source.hide_get()
    rest = evaluated_positions(copy, 1)
    assert np.allclose(evaluated_positions(copy, 9), rest, atol=1e-6)
    # Run again from the rigged copy: the source is rigged again, the first rig replaced.
    assert bpy.context.active_object == copy
    count = len(bpy.data.objects)
    assert extract() == {'FINISHED'}
    assert len(bpy.data.objects) == count
    rig, copy = rig_objects("tube")
    assert rig.animation_data.action is not None


def test_undo_restores_the_scene():
    source = open_sample("waving_arm")
    add_user_group(source)
    bpy.ops.ed.undo_push(message="before extract")
    before = snapshot()
    # undo=True: the operator pushes its own undo step, as a click does (see test_addon_segment).
    assert bpy.ops.meshseg.extract_skeleton('EXEC_DEFAULT', True, use_scene_range=False,
                                            frame_start=1, frame_end=13, step=4) == {'FINISHED'}
    assert snapshot() != before
    bpy.ops.ed.undo()
    assert snapshot() == before
    assert "arm_rig" not in bpy.data.objects and "arm_rigged" not in bpy.data.objects
    assert not bpy.data.objects["arm"].hide_get()
    bpy.ops.ed.redo()
    assert "arm_rig" in bpy.data.objects


def test_connected_bones_keep_their_heads_on_the_parents_tails():
    source = open_sample("walking_quadruped")
    assert extract(connect_bones=True, rigid_tolerance=0.0) == {'FINISHED'}
    rig, _ = rig_objects(source.name)
    connected = [b for b in rig.data.bones if b.use_connect]
    for bone in connected:
        assert np.allclose(bone.head_local, bone.parent.tail_local, atol=1e-5)
    assert len(rig.data.bones) == source.meshseg_result.num_bones > 1
