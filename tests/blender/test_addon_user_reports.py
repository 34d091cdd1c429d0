"""What a new user met: Segment Mesh refuses a broken Mesh Cache as Extract Skeleton does; a
scene range longer than the animation fits only the frames that move (and says so); the rigged
copy shows its segment colours; segment_blend.py --render without a camera frames the object
from a three-quarter view."""

import os
import subprocess

import bpy
import numpy as np
import pytest

from addon_helpers import ROOT, SAMPLES, addon_names, blender_command, open_sample, snapshot
from skeleton_helpers import cache_copy, evaluated_positions, extract, rig_objects, shape_key_frames

segment_colors = addon_names("meshseg.segmentation", "segment_colors")

pytestmark = pytest.mark.usefixtures("meshseg_addon")


def refused(operator, message, **options):
    before = snapshot()
    with pytest.raises(RuntimeError, match=message):
        operator(**options)
    assert snapshot() == before


# ---- Segment Mesh and a broken Mesh Cache ---------------------------------------------------

def test_segment_refuses_a_mesh_cache_with_another_point_count(tmp_path):
    obj = open_sample("bending_tube")
    frames = shape_key_frames(obj, range(1, 4))
    cached = cache_copy(obj, tmp_path / "short.pc2", frames[:, :-10])
    count = len(cached.data.vertices)
    refused(bpy.ops.meshseg.segment,
            f"does not match its Mesh Cache 'cache': {count} vertices in the mesh, {count - 10} "
            f"points in .*short.pc2")


def test_segment_refuses_a_mesh_cache_whose_file_is_missing(tmp_path):
    obj = open_sample("bending_tube")
    cached = cache_copy(obj, tmp_path / "gone.pc2", shape_key_frames(obj, range(1, 4)))
    os.remove(tmp_path / "gone.pc2")
    message = "Mesh Cache modifier 'cache' of 'tube_cached': its file is not found: .*gone.pc2"
    refused(bpy.ops.meshseg.segment, message)
    refused(bpy.ops.meshseg.extract_skeleton, message)
    # A disabled modifier is not read: Segment then runs on the mesh as it is.
    cached.modifiers["cache"].show_viewport = False
    assert bpy.ops.meshseg.segment() == {'FINISHED'}


# ---- a scene range longer than the motion ---------------------------------------------------

def last_moving_frame(obj, frames):
    positions = np.array([evaluated_positions(obj, f) for f in frames])
    steps = np.abs(np.diff(positions, axis=0)).max(axis=(1, 2))
    return frames[np.flatnonzero(steps > 1e-6)[-1] + 1]


def test_shape_keys_shorter_than_the_scene_range():
    obj = open_sample("bending_tube")
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 60
    last = last_moving_frame(obj, list(range(1, 61)))
    assert last < 40  # the sample's keys end long before 60
    assert extract(use_scene_range=True) == {'FINISHED'}
    summary = obj.meshseg_result
    assert (summary.frame_start, summary.frame_end) == (1, last)
    assert f"frames {last + 1}-60 repeat frame {last}" in summary.skeleton_warnings
    assert f"set the range to 1-{last}" in summary.skeleton_warnings
    # The same rig as the range of the motion alone gives, and it holds the pose after it.
    held = summary.error_percent, summary.num_bones
    rig, copy = rig_objects(obj.name)
    after = evaluated_positions(copy, 50)
    assert np.allclose(after, evaluated_positions(copy, last), atol=1e-6)
    obj.hide_set(False)
    scene.frame_end = last
    assert extract(use_scene_range=True) == {'FINISHED'}
    assert "repeat frame" not in obj.meshseg_result.skeleton_warnings
    assert (obj.meshseg_result.error_percent, obj.meshseg_result.num_bones) == pytest.approx(held)


def test_mesh_cache_shorter_than_the_scene_range(tmp_path):
    """A 12-frame cache in a 1-40 scene: frames 13-40 repeat frame 12 and are not fitted."""
    obj = open_sample("bending_tube")
    cached = cache_copy(obj, tmp_path / "twelve.pc2", shape_key_frames(obj, range(1, 13)))
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 40
    assert np.allclose(evaluated_positions(cached, 30), evaluated_positions(cached, 12))
    assert extract(use_scene_range=True, step=4) == {'FINISHED'}
    summary = cached.meshseg_result
    assert (summary.frame_start, summary.frame_end) == (1, 12)
    assert "frames 13-40 repeat frame 12; Mesh Cache 'cache' holds 12 frames" in summary.skeleton_warnings


# ---- the rigged copy in its segment colours ---------------------------------------------------

def test_rigged_copy_shows_its_segment_colours():
    show_segment_colors = addon_names("meshseg.blender.worker", "show_segment_colors")

    obj = open_sample("waving_arm")
    assert extract() == {'FINISHED'}
    _, copy = rig_objects(obj.name)
    colors = copy.data.color_attributes
    assert colors.active_color is not None and colors.active_color.name == "meshseg_segments"
    assert colors.render_color_index == colors.active_color_index
    # What the viewport draws: the evaluated copy (Armature modifier) keeps the colour, and every
    # face has its segment's colour.
    evaluated = copy.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    assert evaluated.color_attributes.active_color.name == "meshseg_segments"
    labels = np.empty(len(copy.data.polygons), dtype=np.int32)
    copy.data.attributes["meshseg_segment_index"].data.foreach_get("value", labels)
    srgb = np.empty(4 * len(copy.data.loops), dtype=np.float32)
    evaluated.color_attributes["meshseg_segments"].data.foreach_get("color_srgb", srgb)
    owner = np.repeat(np.arange(len(copy.data.polygons)), [p.loop_total for p in copy.data.polygons])
    expected = segment_colors(int(labels.max()) + 1)[labels[owner]]
    assert np.abs(np.round(srgb.reshape(-1, 4)[:, :3] * 255) - expected).max() <= 1
    # The 3D view the button was pressed in switches from Material (grey) to the attribute.
    area = next(a for s in bpy.data.screens for a in s.areas if a.type == 'VIEW_3D')
    shading = area.spaces.active.shading
    shading.type, shading.color_type = 'SOLID', 'MATERIAL'
    show_segment_colors(area)
    assert shading.color_type == 'VERTEX'


# ---- segment_blend.py --render without a camera -----------------------------------------------

def test_render_without_a_camera_is_a_three_quarter_view(tmp_path):
    """The tube stands 4 tall on a 0.7 wide base: looking down it is a small disc, from a
    three-quarter view it is much taller than wide. The camera made for it is not saved."""
    obj = open_sample("bending_tube")
    obj.shape_key_clear()  # straight
    for camera in [o for o in bpy.data.objects if o.type == 'CAMERA']:
        bpy.data.objects.remove(camera)
    bpy.context.scene.render.resolution_x = bpy.context.scene.render.resolution_y = 400
    blend, png, out = tmp_path / "no_camera.blend", tmp_path / "tube.png", tmp_path / "out.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    run = subprocess.run(blender_command("--factory-startup", str(blend),
                          "--python-exit-code", "1", "--python",
                          os.path.join(ROOT, "scripts", "segment_blend.py"), "--", "--object",
                          obj.name, "--threshold", "0.3", "--render", str(png), "--out", str(out)),
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    image = bpy.data.images.load(str(png))
    width, height = image.size
    pixels = np.empty(width * height * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    rgb = pixels.reshape(height, width, 4)[:, :, :3]
    drawn = np.abs(rgb - rgb[0, 0]).max(axis=2) > 0.05
    rows, columns = np.flatnonzero(drawn.any(axis=1)), np.flatnonzero(drawn.any(axis=0))
    tall, wide = np.ptp(rows) + 1, np.ptp(columns) + 1
    assert tall > 2 * wide, (tall, wide)
    assert tall > 0.5 * height  # framed: the object fills the picture
    bpy.ops.wm.open_mainfile(filepath=str(out))
    assert not [o for o in bpy.data.objects if o.type == 'CAMERA'] and not bpy.data.cameras
