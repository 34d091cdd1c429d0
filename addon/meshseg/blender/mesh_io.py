"""Blender meshes <-> numpy arrays, in bulk (foreach_get / foreach_set), and what the add-on
writes onto a mesh.

Evaluated versus original mesh: segmentation reads the mesh as evaluated at the current frame
(shape keys, modifiers, any deformer), but writes vertex groups, attributes and seams onto the
original mesh, index for index. That is only meaningful when the modifiers keep the topology
(Armature, Mesh Cache, Displace, Smooth, shape keys...). When they change it (Subdivision,
Mirror, Decimate, Triangulate...) there is no reliable map back from Python, so the read is
refused with a message saying what to do.

What the add-on owns on a mesh (and only this is ever replaced or removed):
- vertex groups named SEGMENT_GROUP_PREFIX + 3 digits, one per segment;
- SEGMENT_COLOR_ATTRIBUTE: BYTE_COLOR on the face-corner domain, every corner of a polygon the
  colour of its segment. (Blender 3.4 to 4.x show only point and corner colours in the viewport;
  a FACE-domain colour would be invisible, so the "face colour" lives on the corners.)
- SEGMENT_INDEX_ATTRIBUTE: INT on the FACE domain, the segment of each polygon;
- INTEREST_ATTRIBUTE: INT on the EDGE domain, 0 or the number of a user interest region;
- OUR_SEAMS_ATTRIBUTE: BOOLEAN on the EDGE domain, the seams a run marked that were not already
  the user's, so that a later run removes those and never the user's own.
"""

import os
from dataclasses import dataclass

import bpy
import numpy as np

from ..polygons import PolygonMesh

SEGMENT_GROUP_PREFIX = "meshseg_segment_"
SEGMENT_COLOR_ATTRIBUTE = "meshseg_segments"
SEGMENT_INDEX_ATTRIBUTE = "meshseg_segment_index"
INTEREST_ATTRIBUTE = "meshseg_interest"
OUR_SEAMS_ATTRIBUTE = "meshseg_seams"


class MeshInputError(ValueError):
    """The object's mesh cannot be segmented as it is; the message says why and what to do."""


def segment_group_name(label):
    return f"{SEGMENT_GROUP_PREFIX}{label:03d}"


def foreach_array(collection, attribute, dtype, count, width=1):
    """`attribute` of every item of a bpy collection as a numpy array (count, or count by
    width), through foreach_get: one call, not a Python loop."""
    buffer = np.empty(count * width, dtype=dtype)
    collection.foreach_get(attribute, buffer)
    return buffer.reshape(-1, width) if width > 1 else buffer


def _topology(mesh):
    return (foreach_array(mesh.edges, "vertices", np.int32, len(mesh.edges), 2),
            foreach_array(mesh.polygons, "loop_total", np.int32, len(mesh.polygons)),
            foreach_array(mesh.loops, "vertex_index", np.int32, len(mesh.loops)))


@dataclass
class MeshCacheFile:
    modifier: str  # the modifier's name
    path: str
    points: int
    frames: int  # frames stored in the file


def _read_cache_header(path, cache_format):
    """(points, frames) of a PC2 or MDD file's header, or None when it cannot be read."""
    with open(path, "rb") as cache:
        header = cache.read(32)
    if cache_format == 'PC2' and len(header) >= 32 and header[:11] == b"POINTCACHE2":
        # signature[12], version, points (int32), start, rate (float32), frames (int32)
        points, frames = (int(np.frombuffer(header[o:o + 4], "<i4")[0]) for o in (16, 28))
        return points, frames
    if cache_format == 'MDD' and len(header) >= 8:
        frames, points = (int(np.frombuffer(header[o:o + 4], ">i4")[0]) for o in (0, 4))
        return points, frames
    return None


def check_mesh_caches(obj):
    """The object's enabled Mesh Cache modifiers, checked. Blender silently ignores one whose
    file is missing or has another point count than the mesh (the mesh stands still), so both
    are refused here, naming the modifier and the counts. Returns [MeshCacheFile]."""
    count = len(obj.data.vertices)
    out = []
    for modifier in obj.modifiers:
        if modifier.type != 'MESH_CACHE' or not modifier.show_viewport:
            continue
        path = bpy.path.abspath(modifier.filepath)
        what = f"Mesh Cache modifier '{modifier.name}' of '{obj.name}'"
        if not os.path.isfile(path):
            raise MeshInputError(f"{what}: its file is not found: {path or '(no file set)'}. "
                                 f"Set the file, or disable the modifier")
        header = _read_cache_header(path, modifier.cache_format)
        if header is None:
            raise MeshInputError(f"{what}: {path} is not a {modifier.cache_format} file")
        points, frames = header
        if points != count:
            raise MeshInputError(
                f"the vertex count of '{obj.name}' does not match its Mesh Cache "
                f"'{modifier.name}': {count} vertices in the mesh, {points} points in {path}")
        out.append(MeshCacheFile(modifier.name, path, points, frames))
    return out


def read_polygon_mesh(context, obj, world_space=True):
    """The object's mesh as evaluated now (depsgraph), in world space (or the object's own
    space), as a PolygonMesh indexed like the original mesh. Raises MeshInputError for an
    empty mesh, a mesh without faces, or modifiers that change the topology."""
    original = obj.data
    if len(original.vertices) == 0:
        raise MeshInputError(f"'{obj.name}' has an empty mesh (no vertices)")
    if len(original.polygons) == 0:
        raise MeshInputError(f"'{obj.name}' has no faces (only vertices or edges): nothing to segment")
    evaluated_object = obj.evaluated_get(context.evaluated_depsgraph_get())
    mesh = evaluated_object.to_mesh()
    try:
        if len(mesh.vertices) != len(original.vertices) or len(mesh.polygons) != len(original.polygons) \
                or not all(np.array_equal(a, b) for a, b in zip(_topology(mesh), _topology(original))):
            raise MeshInputError(
                f"the modifiers of '{obj.name}' change its topology ({len(original.vertices)} "
                f"vertices, {len(original.polygons)} faces before them, {len(mesh.vertices)} and "
                f"{len(mesh.polygons)} after): results could not be mapped back to the original "
                f"vertices. Apply or disable the topology-changing modifiers (Subdivision, "
                f"Mirror, ...) first; deforming ones (Armature, Mesh Cache, shape keys) are fine")
        mesh.calc_loop_triangles()
        V = foreach_array(mesh.vertices, "co", np.float64, len(mesh.vertices), 3)
        triangles = foreach_array(mesh.loop_triangles, "vertices", np.int32, len(mesh.loop_triangles), 3)
        triangle_polygon = foreach_array(mesh.loop_triangles, "polygon_index", np.int32, len(mesh.loop_triangles))
        loop_vertex = foreach_array(mesh.loops, "vertex_index", np.int32, len(mesh.loops))
        loop_polygon = loop_owners(mesh)
        edges = foreach_array(mesh.edges, "vertices", np.int32, len(mesh.edges), 2)
    finally:
        evaluated_object.to_mesh_clear()
    if world_space:
        # Non-uniform object scale then shapes the parts as the user sees them.
        matrix = np.array(obj.matrix_world, dtype=np.float64)
        V = V @ matrix[:3, :3].T + matrix[:3, 3]
    return PolygonMesh(V, triangles, triangle_polygon, len(original.polygons), loop_vertex,
                       loop_polygon, edges)


def read_frames(context, obj, frame_numbers, on_frame=None):
    """(K, #V, 3) positions of the evaluated mesh at each scene frame of frame_numbers, in
    the object's own space (what its modifiers and an armature work in). The scene returns
    to its current frame afterwards. on_frame(index) is called before each frame. Raises
    MeshInputError when the vertex count differs from the original mesh on any frame."""
    scene = context.scene
    current = scene.frame_current, scene.frame_subframe
    count = len(obj.data.vertices)
    frames = np.empty((len(frame_numbers), count, 3), dtype=np.float64)
    buffer = np.empty(3 * count, dtype=np.float32)
    try:
        for index, number in enumerate(frame_numbers):
            if on_frame is not None:
                on_frame(index)
            scene.frame_set(int(number))
            evaluated_object = obj.evaluated_get(context.evaluated_depsgraph_get())
            mesh = evaluated_object.to_mesh()
            try:
                if len(mesh.vertices) != count:
                    raise MeshInputError(
                        f"the vertex count of '{obj.name}' changes over the frames: {count} "
                        f"vertices in the mesh, {len(mesh.vertices)} after its modifiers at "
                        f"frame {number}. A skeleton needs the same vertices in every frame: "
                        f"disable the modifier that adds or removes geometry (Build, Geometry "
                        f"Nodes, Remesh, ...) or fix the cache's point count")
                mesh.vertices.foreach_get("co", buffer)
            finally:
                evaluated_object.to_mesh_clear()
            frames[index] = buffer.reshape(count, 3)
    finally:
        scene.frame_set(current[0], subframe=current[1])
    return frames


def loop_owners(mesh):
    """#loops: the polygon each loop (face corner) belongs to, from loop_start/loop_total."""
    loop_start = foreach_array(mesh.polygons, "loop_start", np.int32, len(mesh.polygons)).astype(np.int64)
    loop_total = foreach_array(mesh.polygons, "loop_total", np.int32, len(mesh.polygons)).astype(np.int64)
    owners = np.repeat(np.arange(len(loop_total), dtype=np.int32), loop_total)
    offset_in_polygon = np.arange(len(owners)) - np.repeat(np.cumsum(loop_total) - loop_total, loop_total)
    out = np.empty(len(mesh.loops), dtype=np.int32)
    out[np.repeat(loop_start, loop_total) + offset_in_polygon] = owners
    return out


# ---- interest edges (the paintbrush) --------------------------------------------------------

def read_interest_regions(mesh):
    """Lists of edge indices, one per interest region number (1, 2, ...), from the mesh in
    Object Mode."""
    attribute = mesh.attributes.get(INTEREST_ATTRIBUTE)
    if attribute is None or attribute.domain != 'EDGE' or attribute.data_type != 'INT':
        return []
    region = foreach_array(attribute.data, "value", np.int32, len(mesh.edges))
    return [np.flatnonzero(region == number) for number in np.unique(region[region > 0])]


def add_interest_region(mesh, edge_mask):
    """Mark the edges of edge_mask (#E bool) as a new interest region (Object Mode); returns
    its number. An edge already in a region moves to the new one."""
    attribute = mesh.attributes.get(INTEREST_ATTRIBUTE)
    if attribute is None:
        attribute = mesh.attributes.new(INTEREST_ATTRIBUTE, 'INT', 'EDGE')
        region = np.zeros(len(mesh.edges), dtype=np.int32)
    else:
        region = foreach_array(attribute.data, "value", np.int32, len(mesh.edges))
    number = int(region.max(initial=0)) + 1
    region[edge_mask] = number
    attribute.data.foreach_set("value", region)
    return number


def selected_edges(mesh):
    return foreach_array(mesh.edges, "select", bool, len(mesh.edges))


# ---- results ------------------------------------------------------------------------------

def srgb_to_linear(c):
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def write_segment_groups(obj, vertex_labels, num_segments):
    """One vertex group per segment, weight 1 on its vertices. Replaces our own groups from an
    earlier run and nothing else; the active group stays the same by name."""
    groups = obj.vertex_groups
    active = groups.active.name if groups.active is not None else None
    for group in [g for g in groups if g.name.startswith(SEGMENT_GROUP_PREFIX)]:
        groups.remove(group)
    order = np.argsort(vertex_labels, kind="stable")
    starts = np.searchsorted(vertex_labels[order], np.arange(num_segments + 1))
    for label in range(num_segments):
        group = groups.new(name=segment_group_name(label))
        group.add(order[starts[label]:starts[label + 1]].tolist(), 1.0, 'REPLACE')
    if active is not None and not active.startswith(SEGMENT_GROUP_PREFIX) and active in groups:
        groups.active_index = groups[active].index


def remove_attribute(mesh, name):
    attribute = mesh.attributes.get(name)
    if attribute is not None:
        mesh.attributes.remove(attribute)


def write_segment_attributes(mesh, polygon_labels, colors_srgb):
    """The per-polygon segment index and its colour on every corner; the colour becomes the
    active (viewport) and render colour attribute."""
    for name in (SEGMENT_COLOR_ATTRIBUTE, SEGMENT_INDEX_ATTRIBUTE):
        remove_attribute(mesh, name)
    index = mesh.attributes.new(SEGMENT_INDEX_ATTRIBUTE, 'INT', 'FACE')
    index.data.foreach_set("value", polygon_labels.astype(np.int32))
    corner_labels = polygon_labels[loop_owners(mesh)]
    rgba = np.ones((len(corner_labels), 4), dtype=np.float32)
    rgba[:, :3] = srgb_to_linear(colors_srgb[corner_labels] / 255.0)
    color = mesh.attributes.new(SEGMENT_COLOR_ATTRIBUTE, 'BYTE_COLOR', 'CORNER')
    color.data.foreach_set("color", rgba.ravel())
    mesh.color_attributes.active_color = mesh.color_attributes[SEGMENT_COLOR_ATTRIBUTE]
    mesh.color_attributes.render_color_index = mesh.color_attributes.active_color_index


def write_seams(mesh, boundary_edges):
    """Seams on boundary_edges. Seams an earlier run added are removed first; the user's own
    seams are never touched; which ones are ours is kept in OUR_SEAMS_ATTRIBUTE."""
    seams = foreach_array(mesh.edges, "use_seam", bool, len(mesh.edges))
    ours = mesh.attributes.get(OUR_SEAMS_ATTRIBUTE)
    if ours is not None:
        seams &= ~foreach_array(ours.data, "value", bool, len(mesh.edges))
        mesh.attributes.remove(ours)
    added = boundary_edges & ~seams
    mesh.edges.foreach_set("use_seam", seams | boundary_edges)
    mesh.attributes.new(OUR_SEAMS_ATTRIBUTE, 'BOOLEAN', 'EDGE').data.foreach_set("value", added)


def remove_our_seams(mesh):
    ours = mesh.attributes.get(OUR_SEAMS_ATTRIBUTE)
    if ours is None:
        return
    seams = foreach_array(mesh.edges, "use_seam", bool, len(mesh.edges))
    mesh.edges.foreach_set("use_seam", seams & ~foreach_array(ours.data, "value", bool, len(mesh.edges)))
    mesh.attributes.remove(ours)
