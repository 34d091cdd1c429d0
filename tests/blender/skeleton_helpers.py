"""Helpers for the Extract Skeleton tests: per-frame positions, the objects a run makes."""

import bpy
import numpy as np

from addon_helpers import addon_names, make_active

# Few frames of the 24 and H on every 4th: the tests stay quick, the motion stays (each sample
# bends through its whole range within frames 1-13).
FRAMES = (1, 13)
STEP = 4


def evaluated_positions(obj, frame):
    """#V by 3 positions of obj's evaluated mesh at `frame`, in its own space."""
    scene = bpy.context.scene
    scene.frame_set(frame)
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    out = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", out)
    evaluated.to_mesh_clear()
    return out.reshape(-1, 3).astype(np.float64)


def extract(**options):
    """extract_skeleton over FRAMES with STEP unless told otherwise."""
    settings = dict(use_scene_range=False, frame_start=FRAMES[0], frame_end=FRAMES[1], step=STEP)
    settings.update(options)
    return bpy.ops.meshseg.extract_skeleton(**settings)


def rig_objects(source_name):
    return bpy.data.objects.get(f"{source_name}_rig"), bpy.data.objects.get(f"{source_name}_rigged")


def native_skeleton(source, frames=FRAMES, step=STEP, **options):
    """extract_skeleton called directly on what the operator reads: the evaluated mesh, object
    space, triangulated by Blender."""
    extract_skeleton = addon_names("meshseg.animation", "extract_skeleton")
    mesh_io = addon_names("meshseg.blender", "mesh_io")

    bpy.context.scene.frame_set(frames[0])
    mesh = mesh_io.read_polygon_mesh(bpy.context, source, world_space=False)
    positions = mesh_io.read_frames(bpy.context, source, list(range(frames[0], frames[1] + 1)))
    return extract_skeleton(mesh.triangles, positions, step=step, **options), positions


def shape_key_frames(obj, frames=range(1, 25)):
    return np.array([evaluated_positions(obj, f) for f in frames])


def cache_copy(obj, path, frames):
    """A copy of obj without shape keys whose motion comes from a Mesh Cache of `frames`."""
    write_pc2 = addon_names("meshseg.animation_io", "write_pc2")

    write_pc2(str(path), frames.astype(np.float32))
    copy = obj.copy()
    copy.data = obj.data.copy()
    copy.name = f"{obj.name}_cached"
    bpy.context.scene.collection.objects.link(copy)
    copy.shape_key_clear()
    cache = copy.modifiers.new("cache", 'MESH_CACHE')
    cache.cache_format = 'PC2'
    cache.filepath = str(path)
    cache.frame_start = bpy.context.scene.frame_start
    make_active(copy)
    return copy


def rms_percent(a, b, diagonal):
    return 100.0 * np.sqrt(np.mean(np.sum((a - b) ** 2, axis=-1))) / diagonal
