"""The sidebar panel: 3D View > Sidebar (N) > meshseg."""

import bpy

from . import interest_edges


class _MeshsegPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "meshseg"


class MESHSEG_PT_main(_MeshsegPanel, bpy.types.Panel):
    bl_label = "meshseg"

    def draw(self, context):
        layout = self.layout
        progress = context.window_manager.meshseg_progress
        if progress.running:
            # The modal worker sets it (worker.py); the status bar shows the same.
            column = layout.column(align=True)
            column.label(text=f"{progress.title}, Esc cancels", icon='TIME')
            row = column.row()
            row.enabled = False  # a display, not a setting
            row.prop(progress, "fraction", text=progress.message, slider=True)
        obj = context.active_object
        if obj is None or obj.type != 'MESH':
            layout.label(text="Select a mesh object", icon='INFO')
        else:
            column = layout.column(align=True)
            column.label(text=obj.name, icon='MESH_DATA')
            column.label(text=f"{len(obj.data.vertices)} vertices, {len(obj.data.polygons)} faces")


class MESHSEG_PT_segment(_MeshsegPanel, bpy.types.Panel):
    bl_label = "Segment"
    bl_parent_id = "MESHSEG_PT_main"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.meshseg
        layout.prop(settings, "threshold")
        layout.prop(settings, "auto_level")
        layout.prop(settings, "model_path")
        layout.label(text="Snake weights")
        column = layout.column(align=True)
        column.prop(settings, "snake_alpha", text="Alpha")
        column.prop(settings, "snake_beta", text="Beta")
        column = layout.column(heading="Use")
        column.prop(settings, "use_interest_edges", text="Interest Edges")
        column.prop(settings, "mark_seams", text="Mark Seams")
        # The button passes the panel's settings; scripts pass their own to bpy.ops.
        operator = layout.operator("meshseg.segment", icon='MOD_EXPLODE')
        settings.copy_options_to(operator)
        layout.operator("meshseg.clear_segmentation", icon='X')


class MESHSEG_PT_skeleton(_MeshsegPanel, bpy.types.Panel):
    bl_label = "Skeleton"
    bl_parent_id = "MESHSEG_PT_main"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.meshseg
        layout.prop(settings, "use_scene_range")
        column = layout.column(align=True)
        if settings.use_scene_range:
            # Greyed, but the frames that will be fitted: the scene's, not the unused settings.
            column.enabled = False
            column.prop(context.scene, "frame_start", text="Frames")
            column.prop(context.scene, "frame_end", text="End")
        else:
            column.prop(settings, "frame_start", text="Frames")
            column.prop(settings, "frame_end", text="End")
        layout.prop(settings, "step")
        # One row: a checkbox label never has to fit the narrow right column alone.
        row = layout.row(heading="Threshold")
        row.prop(settings, "auto_threshold", text="Auto")
        value = row.row()
        value.enabled = not settings.auto_threshold
        value.prop(settings, "skeleton_threshold", text="")
        layout.prop(settings, "skeleton_model_path")
        column = layout.column(heading="Weights")
        column.prop(settings, "refine_weights", text="Refine")
        column.prop(settings, "blend_width", text="Blend")
        layout.prop(settings, "rigid_tolerance")
        column = layout.column(heading="Rig")
        column.prop(settings, "bake_keys")
        column.prop(settings, "root_bone", text="Root Bone")
        column.prop(settings, "connect_bones", text="Connect")
        column.prop(settings, "hide_source", text="Hide Source")
        operator = layout.operator("meshseg.extract_skeleton", icon='ARMATURE_DATA')
        settings.copy_skeleton_options_to(operator)


class MESHSEG_PT_interest_edges(_MeshsegPanel, bpy.types.Panel):
    bl_label = "Interest Edges"
    bl_parent_id = "MESHSEG_PT_main"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        if obj is not None and obj.type == 'MESH':
            count = interest_edges.region_count(context, obj.data)
            layout.label(text=f"{count} region(s) painted" if count else "No regions painted")
        if context.mode != 'EDIT_MESH':
            layout.label(text="Select edges in Edit Mode, then add", icon='INFO')
        row = layout.row(align=True)
        row.operator("meshseg.add_interest_edges", icon='ADD')
        row.operator("meshseg.clear_interest_edges", text="Clear", icon='TRASH')


def _warning_lines(layout, warnings):
    for warning in warnings.split("; ") if warnings else ():
        layout.label(text=warning, icon='ERROR')


class MESHSEG_PT_result(_MeshsegPanel, bpy.types.Panel):
    """The last Segment and the last Extract Skeleton of the active object, each in its box
    (a rigged copy shows the skeleton that made it)."""

    bl_label = "Last Result"
    bl_parent_id = "MESHSEG_PT_main"

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH'

    def draw(self, context):
        layout = self.layout
        summary = context.active_object.meshseg_result
        if not summary.has_segmentation and not summary.has_skeleton:
            layout.label(text="No result yet")
            return
        if summary.has_segmentation:
            box = layout.box().column(align=True)
            box.label(text="Segmentation", icon='MOD_EXPLODE')
            box.label(text=f"Segments {summary.num_segments}")
            box.label(text=f"Time {summary.seconds:.2f} s, frame {summary.frame}")
            added = f", +{summary.added_loops} loops" if summary.added_loops else ""
            box.label(text=f"Threshold {summary.threshold:.3f}{added}")
            box.label(text=f"Model: {summary.model}")
            if summary.num_loose_vertices:
                box.label(text=f"Loose vertices joined: {summary.num_loose_vertices}")
            _warning_lines(box, summary.warnings)
        if summary.has_skeleton:
            box = layout.box().column(align=True)
            box.label(text="Skeleton", icon='ARMATURE_DATA')
            box.label(text=f"Frames {summary.frame_start}-{summary.frame_end}")
            box.label(text=f"Segments {summary.skeleton_segments}, bones {summary.num_bones}")
            box.label(text=f"Error {summary.error_percent:.3f}% (max {summary.max_error_percent:.2f}%)")
            box.label(text=f"Time {summary.skeleton_seconds:.2f} s" + (", keys baked" if summary.baked else ""))
            if not summary.articulated:
                box.label(text="Not articulated motion", icon='ERROR')
            _warning_lines(box, summary.skeleton_warnings)


classes = (MESHSEG_PT_main, MESHSEG_PT_segment, MESHSEG_PT_skeleton, MESHSEG_PT_interest_edges, MESHSEG_PT_result)
