"""Operators.

All real work is in execute(), so a script under `blender -b` runs exactly what a click runs.
Segment's invoke() in the interactive UI runs the same three steps, with the middle one (no
bpy: features, H, pipeline) in a worker thread so that the UI stays live and Esc cancels:

    prepare_segment (main thread, reads bpy) -> compute_segment (no bpy) -> apply_segment (writes)

Nothing is written before apply_segment, so a failure anywhere leaves the scene as it was;
every exception becomes an ERROR report and {'CANCELLED'}.
"""

import os
from dataclasses import dataclass

import bpy
from bpy.types import Operator

from ..polygons import PolygonMesh, segment_polygon_mesh
from ..progress import Stopwatch
from ..segmentation import segment_colors
from . import interest_edges, mesh_io
from . import rig as rigging
from .preferences import resolve_model_path
from .progress import StageProgress
from .properties import SegmentOptions, SkeletonOptions
from .reporting import report_failure
from .worker import ModalWorkerMixin, interactive

SEGMENT_STAGES = ("reading mesh", "features", "segmentation", "mapping", "writing")
# Shares of the whole for the progress bar, and of the native stages within features and
# segmentation: wall-time shares at 400k vertices (bench/run_blender_segment_bench.py).
SEGMENT_STAGE_SHARES = {"reading mesh": 0.03, "features": 0.29, "segmentation": 0.62,
                        "mapping": 0.03, "writing": 0.03}
NATIVE_SUBSTAGES = {
    "features": {"mesh": (0.0, 0.04), "curvature": (0.04, 0.12),
                 "global_curvature": (0.12, 0.45), "shape_diameter": (0.45, 0.95),
                 "edge_assembly": (0.95, 1.0)},
    "segmentation": {"mesh": (0.0, 0.03), "segmentation": (0.03, 1.0)},
}


# ---- the three steps of Segment -----------------------------------------------------------

@dataclass
class SegmentJob:
    """Everything compute_segment needs, read from bpy on the main thread."""

    object_name: str
    mesh: PolygonMesh
    model_path: str  # None: the shipped model
    interest_regions: list
    options: dict
    mark_seams: bool
    frame: int


def prepare_segment(context, obj, settings):
    mesh_io.check_mesh_caches(obj)  # else a broken cache segments the unmoved mesh, silently
    mesh = mesh_io.read_polygon_mesh(context, obj)
    regions = mesh_io.read_interest_regions(obj.data) if settings.use_interest_edges else []
    model_path = resolve_model_path(context, settings.model_path)
    if model_path is not None and not os.path.isfile(model_path):
        raise mesh_io.MeshInputError(f"model file not found: {model_path}")
    return SegmentJob(obj.name, mesh, model_path, regions, settings.segmentation_options(),
                      settings.mark_seams, context.scene.frame_current)


_model_cache = {}


def _load_model(path):
    """The model of a file, re-read only when the file changed (redo reruns are frequent)."""
    from ..model import load_model

    key = (path, os.path.getmtime(path) if path else 0.0)
    if key not in _model_cache:
        _model_cache.clear()
        _model_cache[key] = load_model(path)
    return _model_cache[key]


def clear_caches():
    _model_cache.clear()


def compute_segment(job, on_stage, progress=None):
    """No bpy here: runs in the worker thread of the interactive UI. progress: a native
    Progress that the native stages report to and that cancels them."""
    timer = Stopwatch()
    model = _load_model(job.model_path)
    result = segment_polygon_mesh(job.mesh, model=model, user_edge_regions=job.interest_regions,
                                  on_stage=on_stage, progress=progress, **job.options)
    result.seconds["total"] = timer.seconds()
    return result


def apply_segment(context, obj, job, result):
    """Write the result onto the original mesh; everything is computed before the first write."""
    mesh = obj.data
    if obj.type != 'MESH' or len(mesh.vertices) != len(job.mesh.V) \
            or len(mesh.polygons) != job.mesh.num_polygons or len(mesh.edges) != len(job.mesh.edges):
        raise mesh_io.MeshInputError(f"'{obj.name}' changed while it was being segmented; run again")
    colors = segment_colors(result.num_segments)
    mesh_io.write_segment_groups(obj, result.vertex_labels, result.num_segments)
    mesh_io.write_segment_attributes(mesh, result.polygon_labels, colors)
    if job.mark_seams:
        mesh_io.write_seams(mesh, result.boundary_edges)
    else:
        mesh_io.remove_our_seams(mesh)
    mesh.update()
    summary = obj.meshseg_result
    summary.has_segmentation = True
    summary.num_segments = result.num_segments
    summary.seconds = result.seconds["total"]
    summary.frame = job.frame
    summary.threshold = result.threshold
    summary.added_loops = result.added_loops
    summary.model = os.path.basename(job.model_path) if job.model_path else "shipped model"
    summary.num_loose_vertices = len(result.loose_vertices)
    summary.warnings = "; ".join(result.warnings)


def _active_mesh_poll(cls, context, modes):
    obj = context.active_object
    if obj is None or obj.type != 'MESH':
        cls.poll_message_set("The active object must be a mesh")
        return False
    if context.mode not in modes:
        cls.poll_message_set("Not available in this mode" if len(modes) > 1 else "Switch to Object Mode first")
        return False
    return True


def _compute_segment_with_progress(job, report, progress=None):
    """compute_segment for the Worker: stages become fractions (the native progress moves them
    on within features and segmentation)."""
    def on_stage(name):
        index = SEGMENT_STAGES.index(name)
        start = sum(SEGMENT_STAGE_SHARES[s] for s in SEGMENT_STAGES[:index])
        report(start, f"{name} of '{job.object_name}'", SEGMENT_STAGE_SHARES[name],
               NATIVE_SUBSTAGES.get(name))

    return compute_segment(job, on_stage, progress)


class MESHSEG_OT_segment(ModalWorkerMixin, SegmentOptions, Operator):
    """Segment the active mesh (as evaluated at the current frame) into parts: one vertex
    group per segment and a colour per face"""

    bl_idname = "meshseg.segment"
    bl_label = "Segment Mesh"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return _active_mesh_poll(cls, context, {'OBJECT'})

    def execute(self, context):
        obj = context.active_object
        try:
            with StageProgress(context, "segment", SEGMENT_STAGES) as progress:
                progress.stage("reading mesh")
                job = prepare_segment(context, obj, self)
                result = compute_segment(job, progress.stage)
                progress.stage("writing")
                apply_segment(context, obj, job, result)
        except Exception as error:
            return report_failure(self, error, "Segmentation")
        self._report_done(obj, result)
        return {'FINISHED'}

    def _report_done(self, obj, result):
        for warning in result.warnings:
            self.report({'WARNING'}, warning)
        self.report({'INFO'}, f"Segmented '{obj.name}': {result.num_segments} segments in "
                              f"{result.seconds['total']:.2f} s")

    # -- interactive: worker thread, progress, Esc ------------------------------------------

    what = "Segmentation"

    def invoke(self, context, event):
        if not interactive(context):
            return self.execute(context)
        try:
            job = prepare_segment(context, context.active_object, self)
        except Exception as error:
            return report_failure(self, error, self.what)
        return self.start_worker(context, job, _compute_segment_with_progress, "segment")

    def finish_worker(self, context, job, result):
        obj = bpy.data.objects.get(job.object_name)
        if obj is None or context.mode != 'OBJECT':
            raise mesh_io.MeshInputError(f"'{job.object_name}' is gone or in Edit Mode; run again")
        apply_segment(context, obj, job, result)
        self.show_segment_colors(context)
        self._report_done(obj, result)
        return {'FINISHED'}


# ---- Extract Skeleton ----------------------------------------------------------------------

def prepare_skeleton(context, obj, settings):
    model_path = resolve_model_path(context, settings.skeleton_model_path)
    if model_path is not None and not os.path.isfile(model_path):
        raise mesh_io.MeshInputError(f"model file not found: {model_path}")
    return rigging.prepare_rig(context, obj, settings, model_path)


def compute_skeleton(job, report, progress=None):
    """No bpy here: runs in the worker thread of the interactive UI. (progress: the worker's
    native Progress; the skeleton's stages are cancelled between frames through report.)"""
    return rigging.compute_rig(job, report, _load_model)


def _console_report(title):
    """report(fraction, message) for execute(): console lines in background mode, at most one
    per message."""
    last = [None]

    def report(fraction, message):
        if bpy.app.background and message != last[0]:
            last[0] = message
            print(f"meshseg {title}: {100 * fraction:3.0f}% {message}", flush=True)

    return report


class MESHSEG_OT_extract_skeleton(ModalWorkerMixin, SkeletonOptions, Operator):
    """Extract a skeleton from the animation of the active mesh (shape keys, Mesh Cache or any
    deformer, read per frame) and rig a copy of it: an armature, skin weights, optionally baked
    bone keys"""

    bl_idname = "meshseg.extract_skeleton"
    bl_label = "Extract Skeleton"
    bl_options = {'REGISTER', 'UNDO'}
    what = "Skeleton extraction"

    @classmethod
    def poll(cls, context):
        return _active_mesh_poll(cls, context, {'OBJECT'})

    def execute(self, context):
        source = rigging.rig_source(context.active_object)
        report = _console_report("skeleton")
        try:
            with StageProgress(context, "skeleton", ("reading frames", "skeleton", "rig")) as progress:
                progress.stage("reading frames")
                job = prepare_skeleton(context, source, self)
                progress.stage("skeleton")
                computation = compute_skeleton(job, report)
                progress.stage("rig")
                rig, copy = rigging.apply_rig(context, source, job, computation)
        except Exception as error:
            return report_failure(self, error, self.what)
        self._report_done(source, rig, computation, job)
        return {'FINISHED'}

    def _report_done(self, source, rig, computation, job):
        result = computation.result
        for warning in result.warnings:
            self.report({'WARNING'}, warning)
        if not result.articulated:
            self.report({'WARNING'}, f"The motion of '{source.name}' is not articulated: a rig "
                                     f"reproduces it only within {result.error_percent:.2f}% "
                                     f"(e.g. cloth or soft deformation)")
        baked = ", keys baked" if job.bake_keys else ""
        self.report({'INFO'}, f"Rigged '{source.name}' as '{rig.name}': {result.num_segments} "
                              f"segments, {len(rig.data.bones)} bones{baked}, error "
                              f"{result.error_percent:.3f}% of the diagonal (RMS; largest "
                              f"{result.max_error_percent:.2f}%), frames {job.frame_numbers[0]}-"
                              f"{job.frame_numbers[-1]}, {computation.seconds:.2f} s")

    def invoke(self, context, event):
        if not interactive(context):
            return self.execute(context)
        try:
            job = prepare_skeleton(context, rigging.rig_source(context.active_object), self)
        except Exception as error:
            return report_failure(self, error, self.what)
        return self.start_worker(context, job, compute_skeleton, "skeleton")

    def finish_worker(self, context, job, computation):
        source = bpy.data.objects.get(job.object_name)
        if source is None or context.mode != 'OBJECT':
            raise mesh_io.MeshInputError(f"'{job.object_name}' is gone or not in Object Mode; run again")
        rig, copy = rigging.apply_rig(context, source, job, computation)
        self.show_segment_colors(context)  # the rigged copy in its segment colours
        self._report_done(source, rig, computation, job)
        return {'FINISHED'}


class MESHSEG_OT_clear_segmentation(Operator):
    """Remove what Segment wrote on the active mesh: its vertex groups, colour and index
    attributes and the seams it marked (the user's groups and seams stay)"""

    bl_idname = "meshseg.clear_segmentation"
    bl_label = "Remove Segmentation"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return _active_mesh_poll(cls, context, {'OBJECT'})

    def execute(self, context):
        obj = context.active_object
        mesh = obj.data
        groups = [g for g in obj.vertex_groups if g.name.startswith(mesh_io.SEGMENT_GROUP_PREFIX)]
        names = (mesh_io.SEGMENT_COLOR_ATTRIBUTE, mesh_io.SEGMENT_INDEX_ATTRIBUTE, mesh_io.OUR_SEAMS_ATTRIBUTE)
        if not groups and not any(mesh.attributes.get(n) for n in names):
            self.report({'INFO'}, f"'{obj.name}' has no segmentation")
            return {'CANCELLED'}
        for group in groups:
            obj.vertex_groups.remove(group)
        mesh_io.remove_our_seams(mesh)
        for name in names:
            mesh_io.remove_attribute(mesh, name)
        obj.meshseg_result.has_segmentation = False
        mesh.update()
        self.report({'INFO'}, f"Removed the segmentation of '{obj.name}'")
        return {'FINISHED'}


# ---- interest edges (the thesis' paintbrush) ----------------------------------------------

class MESHSEG_OT_add_interest_edges(Operator):
    """Make the selected edges a user interest region: the next Segment treats them as a
    likely boundary (the thesis' paintbrush)"""

    bl_idname = "meshseg.add_interest_edges"
    bl_label = "Add Interest Edges"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return _active_mesh_poll(cls, context, {'EDIT_MESH', 'OBJECT'})

    def execute(self, context):
        try:
            count, number = interest_edges.add_selected(context, context.active_object.data)
        except Exception as error:
            return report_failure(self, error, "Adding interest edges")
        if count == 0:
            self.report({'ERROR'}, "No edges selected: select the edges of a boundary in Edit Mode first")
            return {'CANCELLED'}
        self.report({'INFO'}, f"Interest region {number}: {count} edges (used by the next Segment)")
        return {'FINISHED'}


class MESHSEG_OT_clear_interest_edges(Operator):
    """Forget all user interest regions of the active mesh"""

    bl_idname = "meshseg.clear_interest_edges"
    bl_label = "Clear Interest Edges"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return _active_mesh_poll(cls, context, {'EDIT_MESH', 'OBJECT'})

    def execute(self, context):
        found = interest_edges.clear(context, context.active_object.data)
        if not found:
            self.report({'INFO'}, "The mesh has no interest edges")
            return {'CANCELLED'}
        self.report({'INFO'}, "Interest edges cleared")
        return {'FINISHED'}


classes = (MESHSEG_OT_segment, MESHSEG_OT_extract_skeleton, MESHSEG_OT_clear_segmentation, MESHSEG_OT_add_interest_edges,
           MESHSEG_OT_clear_interest_edges)
