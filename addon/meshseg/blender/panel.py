"""The sidebar panel: 3D View > Sidebar (N) > meshseg."""

import bpy

from .operators import interest_region_count


class _MeshsegPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "meshseg"


class MESHSEG_PT_main(_MeshsegPanel, bpy.types.Panel):
    bl_label = "meshseg"

    def draw(self, context):
        obj = context.active_object
        if obj is None or obj.type != 'MESH':
            self.layout.label(text="Select a mesh object", icon='INFO')
        else:
            column = self.layout.column(align=True)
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
        layout.prop(settings, "threshold")  # with Auto Level: the lowest threshold tried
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
        column.enabled = not settings.use_scene_range
        column.prop(settings, "frame_start", text="Frames")
        column.prop(settings, "frame_end", text="End")
        layout.prop(settings, "step")
        layout.prop(settings, "auto_threshold", text="Auto Threshold")
        row = layout.row()
        row.enabled = not settings.auto_threshold
        row.prop(settings, "skeleton_threshold")
        layout.prop(settings, "skeleton_model_path")
        column = layout.column(heading="Weights")
        column.prop(settings, "refine_weights", text="Refine")
        column.prop(settings, "blend_width", text="Blend")
        layout.prop(settings, "rigid_tolerance")
        column = layout.column(heading="Rig")
        column.prop(settings, "bake_keys")
        column.prop(settings, "connect_bones", text="Connect")
        column.prop(settings, "hide_source", text="Hide Source")
        operator = layout.operator("meshseg.extract_skeleton", icon='ARMATURE_DATA')
        settings.copy_skeleton_options_to(operator)
        obj = context.active_object
        summary = obj.meshseg_result if obj is not None and obj.type == 'MESH' else None
        if summary is None or not summary.has_skeleton:
            return
        box = layout.box().column(align=True)
        box.label(text=f"Last: frames {summary.frame_start}-{summary.frame_end}")
        box.label(text=f"Segments {summary.num_segments}, bones {summary.num_bones}")
        box.label(text=f"Error {summary.error_percent:.3f}% (max {summary.max_error_percent:.2f}%)")
        box.label(text=f"Time {summary.skeleton_seconds:.2f} s" + (", keys baked" if summary.baked else ""))
        if not summary.articulated:
            box.label(text="Not articulated motion", icon='ERROR')


class MESHSEG_PT_interest_edges(_MeshsegPanel, bpy.types.Panel):
    bl_label = "Interest Edges"
    bl_parent_id = "MESHSEG_PT_main"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        if obj is not None and obj.type == 'MESH':
            count = interest_region_count(context, obj.data)
            layout.label(text=f"{count} region(s) painted" if count else "No regions painted")
        if context.mode != 'EDIT_MESH':
            layout.label(text="Select edges in Edit Mode, then add", icon='INFO')
        row = layout.row(align=True)
        row.operator("meshseg.add_interest_edges", icon='ADD')
        row.operator("meshseg.clear_interest_edges", text="Clear", icon='TRASH')


class MESHSEG_PT_result(_MeshsegPanel, bpy.types.Panel):
    bl_label = "Last Result"
    bl_parent_id = "MESHSEG_PT_main"

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH'

    def draw(self, context):
        layout = self.layout
        summary = context.active_object.meshseg_result
        if not summary.has_segmentation:
            layout.label(text="Not segmented yet")
            return
        column = layout.column(align=True)
        column.label(text=f"Segments: {summary.num_segments}")
        column.label(text=f"Time: {summary.seconds:.2f} s (frame {summary.frame})")
        added = f" (+{summary.added_loops} loops of other levels)" if summary.added_loops else ""
        column.label(text=f"Threshold: {summary.threshold:.3f}{added}")
        column.label(text=f"Model: {summary.model}")
        if summary.num_loose_vertices:
            column.label(text=f"Loose vertices joined: {summary.num_loose_vertices}")
        if summary.warnings:
            for warning in summary.warnings.split("; "):
                column.label(text=warning, icon='ERROR')


classes = (MESHSEG_PT_main, MESHSEG_PT_segment, MESHSEG_PT_skeleton, MESHSEG_PT_interest_edges, MESHSEG_PT_result)
