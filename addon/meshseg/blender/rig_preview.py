"""A picture of a rigged result without a GPU: the rigged mesh as evaluated on a few frames,
faces in their segment colours, bones as lines, side by side (meshseg.preview's numpy
rasteriser; headless Blender's Workbench does not draw armatures)."""

import numpy as np

from ..preview import render, view_rotation, write_png
from ..segmentation import segment_colors
from . import mesh_io


def _evaluated_world_mesh(context, obj):
    evaluated = obj.evaluated_get(context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    try:
        mesh.calc_loop_triangles()
        V = mesh_io.foreach_array(mesh.vertices, "co", np.float64, len(mesh.vertices), 3)
        triangles = mesh_io.foreach_array(mesh.loop_triangles, "vertices", np.int32, len(mesh.loop_triangles), 3)
        polygon = mesh_io.foreach_array(mesh.loop_triangles, "polygon_index", np.int32, len(mesh.loop_triangles))
    finally:
        evaluated.to_mesh_clear()
    matrix = np.array(obj.matrix_world)
    return V @ matrix[:3, :3].T + matrix[:3, 3], triangles, polygon


def _bone_lines(rig):
    matrix = np.array(rig.matrix_world)
    lines = []
    for bone in rig.pose.bones:
        ends = np.array([bone.head, bone.tail]) @ matrix[:3, :3].T + matrix[:3, 3]
        lines.append((ends, (20, 20, 20), 3))
    heads = np.array([b.head for b in rig.pose.bones]) @ matrix[:3, :3].T + matrix[:3, 3]
    return lines, heads


def render_rig(context, mesh_obj, rig, frames, path, size=420, azimuth=35.0, elevation=15.0):
    """Write a PNG of mesh_obj (with a meshseg_segment_index face attribute) and rig's bones
    at each scene frame of `frames`, left to right. Returns the path."""
    scene = context.scene
    current = scene.frame_current
    labels = mesh_io.foreach_array(mesh_obj.data.attributes[mesh_io.SEGMENT_INDEX_ATTRIBUTE].data, "value",
                          np.int32, len(mesh_obj.data.polygons))
    colors = segment_colors(int(labels.max()) + 1)
    rotation = view_rotation(azimuth, elevation, up_axis=2)
    images = []
    try:
        for frame in frames:
            scene.frame_set(int(frame))
            V, F, polygon = _evaluated_world_mesh(context, mesh_obj)
            lines, heads = _bone_lines(rig)
            images.append(render(V, F, colors[labels[polygon]].astype(np.uint8), size=size,
                                 rotation=rotation, polylines=lines,
                                 points=[(heads, (200, 0, 0), 4)]))
    finally:
        scene.frame_set(current)
    write_png(path, np.concatenate(images, axis=1))
    return path
