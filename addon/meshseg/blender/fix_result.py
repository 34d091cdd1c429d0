"""Fixing a result by hand: Merge Segments, Split Segment (at a painted edge loop), Refit Rig
(from the segments as they are now, without the boundary function).

The segments are what Segment Mesh and Extract Skeleton write (mesh_io): the vertex groups
"meshseg_segment_NNN" (weight 1, segment NNN) and the face attribute "meshseg_segment_index".
Merge and Split rewrite both, and the face colours; Refit reads the vertex groups, so a group
edited by hand (Assign / Remove in Object Data > Vertex Groups) counts too. A polygon takes
the face attribute's segment when one of its vertices is in that group, else the segment most
of its vertices are in.

Refit Rig runs on the rigged copy (or on a mesh Segment Mesh wrote segments on): the motion
is read from the source object again, and meshseg.animation.skeleton_from_labels builds the
skeleton and the rig from the segments without features, the boundary function H, merging or
cuts by motion; then the rig and the copy are replaced, as Extract Skeleton does.

Everything is computed before the first write: a failure leaves the scene as it was. Merge
and Split work in Object and Edit Mode (Edit Mode is left for the write and entered again).
"""

import bpy
import numpy as np
from bpy.props import IntProperty
from bpy.types import Operator

from ..polygons import compact_triangles, connected_components
from ..progress import Stopwatch
from ..segmentation import segment_colors
from . import interest_edges, mesh_io
from . import rig as rigging
from .panel import _MeshsegPanel
from .properties import SkeletonOptions
from .reporting import report_failure


class FixError(mesh_io.MeshInputError):
    """A merge, split or refit that cannot be done as asked; the message says what to do."""


# ---- reading the segments ---------------------------------------------------------------------

def segment_group_numbers(obj):
    """{vertex group index: segment number} of our segment groups."""
    out = {}
    for group in obj.vertex_groups:
        suffix = group.name[len(mesh_io.SEGMENT_GROUP_PREFIX):]
        if group.name.startswith(mesh_io.SEGMENT_GROUP_PREFIX) and suffix.isdigit():
            out[group.index] = int(suffix)
    return out


def read_vertex_segments(obj):
    """#V segment of each vertex from the segment groups (the group of largest weight; -1 in
    none)."""
    numbers = segment_group_numbers(obj)
    labels = np.full(len(obj.data.vertices), -1, dtype=np.int64)
    if not numbers:
        return labels
    for vertex in obj.data.vertices:
        best = 0.0
        for element in vertex.groups:
            number = numbers.get(element.group)
            if number is not None and element.weight > best:
                best, labels[vertex.index] = element.weight, number
    return labels


def mesh_topology(mesh):
    """(loop vertex, loop polygon, loop edge) of a mesh in Object Mode."""
    loops = len(mesh.loops)
    return (mesh_io.foreach_array(mesh.loops, "vertex_index", np.int64, loops),
            mesh_io.loop_owners(mesh).astype(np.int64),
            mesh_io.foreach_array(mesh.loops, "edge_index", np.int64, loops))


def read_face_attribute(mesh):
    attribute = mesh.attributes.get(mesh_io.SEGMENT_INDEX_ATTRIBUTE)
    if attribute is None or attribute.domain != 'FACE' or attribute.data_type != 'INT':
        return None
    return mesh_io.foreach_array(attribute.data, "value", np.int64, len(mesh.polygons))


def polygon_segments(vertex_labels, loop_vertex, loop_polygon, num_polygons, face_attribute):
    """#P segment of each polygon: the face attribute's where one of its vertices is in that
    segment, else the segment most of its vertices are in (ties: the lower)."""
    corner = vertex_labels[loop_vertex]
    out = np.full(num_polygons, -1, dtype=np.int64)
    if face_attribute is not None:
        agrees = np.zeros(num_polygons, dtype=bool)
        np.logical_or.at(agrees, loop_polygon, corner == face_attribute[loop_polygon])
        out[agrees] = face_attribute[agrees]
    rest = np.flatnonzero(out < 0)
    if len(rest):
        order = np.argsort(loop_polygon, kind="stable")
        starts = np.searchsorted(loop_polygon[order], np.arange(num_polygons + 1))
        for p in rest:
            labels = corner[order[starts[p]:starts[p + 1]]]
            labels = labels[labels >= 0]
            if len(labels):
                values, counts = np.unique(labels, return_counts=True)
                out[p] = values[np.argmax(counts)]
    return out


def read_segments(obj):
    """(vertex labels #V, polygon labels #P) of the object's segments. Raises FixError when it
    has no segment groups or a vertex is in none."""
    mesh = obj.data
    vertex_labels = read_vertex_segments(obj)
    if not (vertex_labels >= 0).any():
        raise FixError(f"'{obj.name}' has no segments (vertex groups "
                       f"{mesh_io.SEGMENT_GROUP_PREFIX}NNN): run Segment Mesh or Extract "
                       f"Skeleton first, or select the rigged copy")
    missing = np.flatnonzero(vertex_labels < 0)
    if len(missing):
        raise FixError(f"{len(missing)} vertices of '{obj.name}' are in no segment group (e.g. "
                       f"vertex {int(missing[0])}): assign them to one (Object Data > Vertex "
                       f"Groups > Assign)")
    loop_vertex, loop_polygon, _ = mesh_topology(mesh)
    polygon_labels = polygon_segments(vertex_labels, loop_vertex, loop_polygon,
                                      len(mesh.polygons), read_face_attribute(mesh))
    return vertex_labels, polygon_labels


def compact_labels(vertex_labels, polygon_labels):
    """Segment numbers made 0..S-1 in their order (a merge leaves a gap); returns (vertex
    labels, polygon labels, S)."""
    used, inverse = np.unique(np.concatenate([vertex_labels, polygon_labels]), return_inverse=True)
    n = len(vertex_labels)
    return inverse[:n], inverse[n:], len(used)


def write_segments(obj, vertex_labels, polygon_labels):
    """Our groups, face attribute and colours from the labels (0..S-1), and the summary."""
    vertex_labels, polygon_labels, count = compact_labels(vertex_labels, polygon_labels)
    mesh_io.write_segment_groups(obj, vertex_labels, count)
    mesh_io.write_segment_attributes(obj.data, polygon_labels, segment_colors(count))
    obj.data.update()
    summary = obj.meshseg_result
    if summary.has_segmentation:
        summary.num_segments = count
    return count


# ---- merge ------------------------------------------------------------------------------------

def selected_segments(mesh, vertex_labels, polygon_labels):
    """The segments of the selected faces, else of the selected vertices (Object Mode data)."""
    faces = mesh_io.foreach_array(mesh.polygons, "select", bool, len(mesh.polygons))
    if faces.any():
        return sorted(set(polygon_labels[faces].tolist()))
    vertices = mesh_io.foreach_array(mesh.vertices, "select", bool, len(mesh.vertices))
    return sorted(set(vertex_labels[vertices].tolist()))


def merged_labels(vertex_labels, polygon_labels, loop_vertex, loop_polygon, first, second):
    """Labels with segment `second` merged into `first` (both must exist and touch)."""
    present = set(vertex_labels.tolist())
    for number in (first, second):
        if number not in present:
            raise FixError(f"there is no segment {number} (segments: "
                           f"{', '.join(map(str, sorted(present)))})")
    if first == second:
        raise FixError(f"segment {first} given twice: merging needs two segments")
    # Touching: a vertex with polygons of both (polygons share a vertex).
    corner_label = polygon_labels[loop_polygon]
    has = {number: np.zeros(len(vertex_labels), dtype=bool) for number in (first, second)}
    for number in (first, second):
        has[number][loop_vertex[corner_label == number]] = True
    if not (has[first] & has[second]).any():
        raise FixError(f"segments {first} and {second} do not touch: a merged segment must be "
                       f"one connected part to get one bone")
    keep, gone = min(first, second), max(first, second)
    vertex_labels, polygon_labels = vertex_labels.copy(), polygon_labels.copy()
    vertex_labels[vertex_labels == gone] = keep
    polygon_labels[polygon_labels == gone] = keep
    return vertex_labels, polygon_labels, keep


# ---- split ------------------------------------------------------------------------------------

def edge_polygons(loop_edge, loop_polygon, num_edges):
    """#E by 2 polygons of each edge (-1 where there is none; an edge with more than two
    polygons keeps two)."""
    out = np.full((num_edges, 2), -1, dtype=np.int64)
    order = np.argsort(loop_edge, kind="stable")
    edges, polygons = loop_edge[order], loop_polygon[order]
    first = np.ones(len(edges), dtype=bool)
    first[1:] = edges[1:] != edges[:-1]
    out[edges[first], 0] = polygons[first]
    second = ~first
    out[edges[second], 1] = polygons[second]
    return out


def split_labels(vertex_labels, polygon_labels, polygon_area, loop_vertex, loop_polygon,
                 edge_pairs, cut_edges):
    """Labels with the segment that the edges `cut_edges` lie in cut along them: the smaller
    side (by area) becomes a new segment. Returns (vertex labels, polygon labels, segment cut,
    new segment)."""
    pairs = edge_pairs[cut_edges]
    inner = (pairs[:, 1] >= 0) & (polygon_labels[pairs[:, 0]] == polygon_labels[pairs[:, 1]])
    segments = sorted(set(polygon_labels[pairs[inner, 0]].tolist()))
    if not segments:
        raise FixError("the painted loop runs only along segment borders or the mesh's edge: "
                       "paint it across the segment to split")
    if len(segments) > 1:
        raise FixError(f"the painted loop runs inside segments {', '.join(map(str, segments))}: "
                       f"paint it inside the one segment to split")
    segment = segments[0]
    members = np.flatnonzero(polygon_labels == segment)
    both = (edge_pairs[:, 1] >= 0)
    same = both & (polygon_labels[edge_pairs[:, 0]] == segment) \
        & (polygon_labels[np.maximum(edge_pairs[:, 1], 0)] == segment)
    before = connected_components(members, edge_pairs[same])
    is_cut = np.zeros(len(edge_pairs), dtype=bool)
    is_cut[cut_edges] = True
    after = connected_components(members, edge_pairs[same & ~is_cut])
    count_before, count_after = len(set(before.values())), len(set(after.values()))
    if count_after == count_before:
        raise FixError(f"the painted loop does not cut segment {segment} in two: paint a closed "
                       f"loop of edges around it (in Edit Mode, Alt+click selects an edge loop)")
    if count_after > count_before + 1:
        raise FixError(f"the painted loop cuts segment {segment} into {count_after - count_before + 1} "
                       f"parts: paint one closed loop")
    # The part of the one component that was cut with the smaller area becomes the new segment.
    area = {}
    for p, root in after.items():
        area[root] = area.get(root, 0.0) + polygon_area[p]
    pieces = {}
    for p, root in after.items():
        pieces.setdefault(before[p], set()).add(root)
    cut_component = next(c for c, roots in pieces.items() if len(roots) == 2)
    smaller = min(pieces[cut_component], key=lambda r: (area[r], r))
    new = int(max(vertex_labels.max(), polygon_labels.max())) + 1
    polygon_labels = polygon_labels.copy()
    moved = np.array([p for p, root in after.items() if root == smaller], dtype=np.int64)
    polygon_labels[moved] = new
    # The segment's vertices go to the side with the larger area of their polygons.
    vertex_labels = vertex_labels.copy()
    corner_area = polygon_area[loop_polygon]
    new_area = np.zeros(len(vertex_labels))
    old_area = np.zeros(len(vertex_labels))
    np.add.at(new_area, loop_vertex, np.where(polygon_labels[loop_polygon] == new, corner_area, 0.0))
    np.add.at(old_area, loop_vertex, np.where(polygon_labels[loop_polygon] == segment, corner_area, 0.0))
    vertex_labels[(vertex_labels == segment) & (new_area > old_area)] = new
    for number, name in ((new, "cut off"), (segment, "left")):
        if not (vertex_labels == number).any():
            raise FixError(f"the part of segment {segment} {name} by the loop has no vertex of its "
                           f"own (the loop is next to the segment's border): paint it further in")
    return vertex_labels, polygon_labels, segment, new


def painted_loop(mesh, region):
    """Edge indices of interest region `region` (0: the last painted one)."""
    regions = mesh_io.read_interest_regions(mesh)
    if not regions:
        raise FixError("no edge loop is painted: select the loop's edges in Edit Mode and press "
                       "Add Interest Edges (Interest Edges panel) first")
    if region == 0:
        return regions[-1], len(regions)
    if region > len(regions):
        raise FixError(f"there is no interest region {region} (the mesh has {len(regions)})")
    return regions[region - 1], region


# ---- operators --------------------------------------------------------------------------------

def _mesh_poll(cls, context, modes):
    obj = context.active_object
    if obj is None or obj.type != 'MESH':
        cls.poll_message_set("The active object must be a mesh")
        return False
    if context.mode not in modes:
        cls.poll_message_set("Switch to Object Mode first" if modes == {'OBJECT'}
                             else "Not available in this mode")
        return False
    if not segment_group_numbers(obj):
        cls.poll_message_set("The mesh has no segments: run Segment Mesh or Extract Skeleton "
                             "first (or select the rigged copy)")
        return False
    return True


class _InObjectMode:
    """Available in Object and Edit Mode on a segmented mesh; runs the operator's work in Object
    Mode (where the mesh data is current) and returns to Edit Mode after it, whether it
    succeeded or not."""

    @classmethod
    def poll(cls, context):
        return _mesh_poll(cls, context, {'OBJECT', 'EDIT_MESH'})

    def execute(self, context):
        in_edit = context.mode == 'EDIT_MESH'
        if in_edit:
            bpy.ops.object.mode_set(mode='OBJECT')
        try:
            return self.run(context, context.active_object)
        finally:
            if in_edit:
                bpy.ops.object.mode_set(mode='EDIT')


class MESHSEG_OT_merge_segments(_InObjectMode, Operator):
    """Merge two segments into one (its vertex groups, face colours): the segments of the
    selected faces or vertices, or the two numbers given. Refit Rig then gives them one bone"""

    bl_idname = "meshseg.merge_segments"
    bl_label = "Merge Segments"
    bl_options = {'REGISTER', 'UNDO'}

    first: IntProperty(name="First", default=-1, min=-1,
                       description="Number of a segment to merge (group meshseg_segment_NNN); "
                       "-1: the segments of the selection")
    second: IntProperty(name="Second", default=-1, min=-1,
                        description="Number of the other segment; -1: the segments of the "
                        "selection")

    def run(self, context, obj):
        try:
            mesh = obj.data
            vertex_labels, polygon_labels = read_segments(obj)
            if (self.first < 0) != (self.second < 0):
                raise FixError("give both segment numbers, or neither (the selection's)")
            if self.first < 0:
                chosen = selected_segments(mesh, vertex_labels, polygon_labels)
                if len(chosen) != 2:
                    found = f"segments {', '.join(map(str, chosen))}" if chosen else "nothing"
                    raise FixError(f"select faces (or vertices) of exactly two segments; the "
                                   f"selection has {found}")
                first, second = chosen
            else:
                first, second = self.first, self.second
            loop_vertex, loop_polygon, _ = mesh_topology(mesh)
            vertex_labels, polygon_labels, kept = merged_labels(
                vertex_labels, polygon_labels, loop_vertex, loop_polygon, first, second)
            count = write_segments(obj, vertex_labels, polygon_labels)
        except Exception as error:
            return report_failure(self, error, "Merging segments")
        self.report({'INFO'}, f"Merged segments {first} and {second} of '{obj.name}': "
                              f"{count} segment(s); Refit Rig makes the rig of them")
        return {'FINISHED'}


class MESHSEG_OT_split_segment(_InObjectMode, Operator):
    """Split a segment in two along the painted edge loop (an interest region: select a closed
    loop of edges in Edit Mode, Add Interest Edges). Refit Rig then gives each part a bone"""

    bl_idname = "meshseg.split_segment"
    bl_label = "Split Segment"
    bl_options = {'REGISTER', 'UNDO'}

    region: IntProperty(name="Region", default=0, min=0,
                        description="Interest region (painted edges) to cut along, by number; "
                        "0: the last one painted")

    def run(self, context, obj):
        try:
            mesh = obj.data
            vertex_labels, polygon_labels = read_segments(obj)
            cut_edges, region = painted_loop(mesh, self.region)
            loop_vertex, loop_polygon, loop_edge = mesh_topology(mesh)
            pairs = edge_polygons(loop_edge, loop_polygon, len(mesh.edges))
            area = mesh_io.foreach_array(mesh.polygons, "area", np.float64, len(mesh.polygons))
            vertex_labels, polygon_labels, segment, new = split_labels(
                vertex_labels, polygon_labels, area, loop_vertex, loop_polygon, pairs, cut_edges)
            count = write_segments(obj, vertex_labels, polygon_labels)
        except Exception as error:
            return report_failure(self, error, "Splitting the segment")
        self.report({'INFO'}, f"Split segment {segment} of '{obj.name}' along interest region "
                              f"{region}: {count} segment(s); Refit Rig makes the rig of them")
        return {'FINISHED'}


def refit_options(settings):
    """skeleton_from_labels options of the Extract Skeleton settings (the threshold is the
    boundary function's, not used)."""
    options = settings.skeleton_options()
    options.pop("threshold", None)
    return options


def prepare_refit(context, obj, settings):
    """(source, RigJob, triangle labels): the motion read from the source, the segments from
    obj (the rigged copy or the source itself)."""
    source = rigging.rig_source(obj)
    vertex_labels, polygon_labels = read_segments(obj)
    if len(obj.data.vertices) != len(source.data.vertices) \
            or len(obj.data.polygons) != len(source.data.polygons):
        raise FixError(f"'{obj.name}' no longer has the vertices and faces of its source "
                       f"'{source.name}': run Extract Skeleton again")
    job = rigging.prepare_rig(context, source, settings, None)
    job.options = refit_options(settings)
    triangle_labels = polygon_labels[job.mesh.triangle_polygon]
    return source, job, triangle_labels


def compute_refit(job, triangle_labels):
    """No bpy: the skeleton and rig of the segments as they are (no boundary function)."""
    from ..animation import skeleton_from_labels

    timer = Stopwatch()
    compact = compact_triangles(job.mesh)
    result = skeleton_from_labels(compact.F, job.frames[:, compact.used], triangle_labels,
                                  **job.options)
    return rigging.rig_computation(job, compact, result, timer)


class MESHSEG_OT_refit_rig(SkeletonOptions, Operator):
    """Fit the rig again from the segments as they are now (vertex groups meshseg_segment_NNN,
    after Merge, Split or editing them), without recomputing the boundary function: replaces
    the rig and the rigged copy"""

    bl_idname = "meshseg.refit_rig"
    bl_label = "Refit Rig"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return _mesh_poll(cls, context, {'OBJECT'})

    def draw(self, context):
        # Only what a refit uses (no boundary function: no threshold, model or step).
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "use_scene_range")
        if not self.use_scene_range:
            layout.prop(self, "frame_start")
            layout.prop(self, "frame_end")
        for name in ("refine_weights", "blend_width", "root_bone", "bake_keys", "connect_bones",
                     "hide_source"):
            layout.prop(self, name)

    def execute(self, context):
        obj = context.active_object
        before = obj.meshseg_result.error_percent if obj.meshseg_result.has_skeleton else None
        try:
            source, job, triangle_labels = prepare_refit(context, obj, self)
            computation = compute_refit(job, triangle_labels)
            rig, copy = rigging.apply_rig(context, source, job, computation)
        except Exception as error:
            return report_failure(self, error, "Refitting the rig")
        result = computation.result
        for warning in result.warnings:
            self.report({'WARNING'}, warning)
        was = f" (was {before:.3f}%)" if before is not None else ""
        self.report({'INFO'}, f"Refitted '{source.name}' as '{rig.name}' from "
                              f"{result.num_segments} segments: {len(rig.data.bones)} bones, "
                              f"error {result.error_percent:.3f}%{was} of the diagonal, "
                              f"{computation.seconds:.2f} s")
        return {'FINISHED'}


class MESHSEG_PT_fix_result(_MeshsegPanel, bpy.types.Panel):
    """Merge, split, refit: below Interest Edges, where the loop to split along is painted."""

    bl_label = "Fix Result"
    bl_parent_id = "MESHSEG_PT_main"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        if obj is None or obj.type != 'MESH':
            layout.label(text="Select a mesh object", icon='INFO')
            return
        count = len(segment_group_numbers(obj))
        layout.label(text=f"{count} segment(s)" if count else "No segments yet",
                     icon='MOD_EXPLODE')
        layout.operator("meshseg.merge_segments", icon='AUTOMERGE_ON')
        regions = interest_edges.region_count(context, obj.data)
        layout.operator("meshseg.split_segment", icon='MOD_EDGESPLIT')
        if not regions:
            layout.label(text="Paint a loop in Interest Edges to split", icon='INFO')
        operator = layout.operator("meshseg.refit_rig", icon='ARMATURE_DATA')
        context.scene.meshseg.copy_skeleton_options_to(operator)


operator_classes = (MESHSEG_OT_merge_segments, MESHSEG_OT_split_segment, MESHSEG_OT_refit_rig)
panel_classes = (MESHSEG_PT_fix_result,)
