"""Settings shown in the panel (per scene) and the last result (per object).

The segmentation options are declared once in `SegmentOptions` and mixed into both the scene
settings and the operator, so the panel and `bpy.ops.meshseg.segment(...)` take the same names.
Defaults come from the C++ options struct (SPEC: never typed twice)."""

import bpy
from bpy.props import BoolProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from ..animation import skeleton_option_defaults
from ..segmentation import segmentation_option_defaults

_DEFAULTS = segmentation_option_defaults()
_SKELETON_DEFAULTS = skeleton_option_defaults()


class SegmentOptions:
    threshold: FloatProperty(
        name="Threshold",
        description="Edges whose learned boundary value H exceeds this form interest regions; "
        "lower = more segments (H is in [-1, 1]). With Auto Level, the thresholds tried start "
        "two steps (0.1) below it",
        default=_DEFAULTS["threshold"], min=-1.0, max=1.0, step=5, precision=3,
    )
    auto_level: BoolProperty(
        name="Auto Level",
        description="Try thresholds from 0.1 below Threshold up, keep the segmentation whose boundaries "
        "carry the most boundary evidence and add the strong loops of the other thresholds "
        "(off: segment at Threshold exactly)",
        default=_DEFAULTS["levels"] > 1,
    )
    model_path: StringProperty(
        name="Model",
        description="Boundary model file (JSON); empty = the add-on preference, or the "
        "shipped model",
        subtype='FILE_PATH', default="",
    )
    snake_alpha: FloatProperty(
        name="Snake Alpha",
        description="Weight of the snake's elasticity (contour length) term",
        default=_DEFAULTS["snake_alpha"], min=0.0, soft_max=1.0,
    )
    snake_beta: FloatProperty(
        name="Snake Beta",
        description="Weight of the snake's bending (smoothness) term",
        default=_DEFAULTS["snake_beta"], min=0.0, soft_max=1.0,
    )
    mark_seams: BoolProperty(
        name="Mark Seams",
        description="Mark the segment boundaries as UV seams (user seams are kept; seams "
        "from an earlier run are replaced)",
        default=False,
    )
    use_interest_edges: BoolProperty(
        name="Use Interest Edges",
        description="Add the mesh's interest edges (Add Interest Edges) as extra regions",
        default=True,
    )

    def segmentation_options(self):
        """The options of meshseg's segment() that these properties set."""
        levels = _DEFAULTS["levels"] if self.auto_level else 1
        return dict(threshold=self.threshold, levels=levels, snake_alpha=self.snake_alpha,
                    snake_beta=self.snake_beta)

    def copy_options_to(self, target):
        for name in SegmentOptions.__annotations__:
            setattr(target, name, getattr(self, name))


class SkeletonOptions:
    """Options of Extract Skeleton (panel settings and operator alike; prefixed where Segment
    has an option of the same name with another meaning)."""

    use_scene_range: BoolProperty(
        name="Scene Range",
        description="Use the scene's frame range (else Start and End)",
        default=True,
    )
    frame_start: IntProperty(name="Start", description="First frame; the rest pose", default=1)
    frame_end: IntProperty(name="End", description="Last frame", default=250)
    step: IntProperty(
        name="Step",
        description="Compute the boundary function on every n-th frame (the rig is fitted to "
        "every frame); larger = faster",
        default=1, min=1, soft_max=10,
    )
    auto_threshold: BoolProperty(
        name="Automatic Threshold",
        description="Choose the threshold from the merged boundary function (else Threshold)",
        default=True,
    )
    skeleton_threshold: FloatProperty(
        name="Threshold",
        description="Edges whose merged boundary value H exceeds this form interest regions; "
        "lower = more segments",
        default=_DEFAULTS["threshold"], min=-1.0, max=1.0, step=5, precision=3,
    )
    skeleton_model_path: StringProperty(
        name="Model",
        description="Boundary model file (JSON); empty = the add-on preference, or the "
        "shipped model",
        subtype='FILE_PATH', default="",
    )
    refine_weights: BoolProperty(
        name="Refine Weights",
        description="Fit the weights near the joints to the frames by least squares (off: "
        "quicker, geometric blend only)",
        default=_SKELETON_DEFAULTS["refine_weights"],
    )
    blend_width: FloatProperty(
        name="Blend Width",
        description="Width of the weight blend on each side of a joint, fraction of the "
        "bounding-box diagonal",
        default=_SKELETON_DEFAULTS["blend_width"], min=0.0, soft_max=0.2, precision=3,
    )
    rigid_tolerance: FloatProperty(
        name="Rigid Merge",
        description="Merge neighbouring segments that move as one within this fraction of the "
        "diagonal (0 = keep every segment)",
        default=_SKELETON_DEFAULTS["rigid_tolerance"], min=0.0, soft_max=0.05, precision=4,
    )
    bake_keys: BoolProperty(
        name="Bake Keys",
        description="Key the bones on every frame so that the armature alone reproduces the "
        "animation",
        default=True,
    )
    connect_bones: BoolProperty(
        name="Connect Bones",
        description="Connect a bone to its parent where its head is the parent's tail (a "
        "connected bone cannot translate, so the baked motion is a little less exact)",
        default=False,
    )
    hide_source: BoolProperty(
        name="Hide Source",
        description="Hide the animated source object (viewport and render) once its rigged "
        "copy exists; the source itself is never changed",
        default=True,
    )

    def frame_range(self, scene):
        if self.use_scene_range:
            return scene.frame_start, scene.frame_end
        return self.frame_start, self.frame_end

    def skeleton_options(self):
        """Options of meshseg.animation.extract_skeleton these properties set."""
        options = dict(refine_weights=self.refine_weights, blend_width=self.blend_width,
                       rigid_tolerance=self.rigid_tolerance)
        if not self.auto_threshold:
            options["threshold"] = self.skeleton_threshold
        return options

    def copy_skeleton_options_to(self, target):
        for name in SkeletonOptions.__annotations__:
            setattr(target, name, getattr(self, name))


class MESHSEG_PG_settings(SegmentOptions, SkeletonOptions, bpy.types.PropertyGroup):
    """Scene.meshseg: what the sidebar panel edits."""


class MESHSEG_PG_result(bpy.types.PropertyGroup):
    """Object.meshseg_result: summary of the last run on the object (Segment, Extract
    Skeleton)."""

    has_segmentation: BoolProperty(default=False)
    num_segments: IntProperty(name="Segments", default=0)
    seconds: FloatProperty(name="Time", default=0.0, unit='TIME_ABSOLUTE', precision=2)
    frame: IntProperty(name="Frame", default=0)
    threshold: FloatProperty(name="Threshold", default=0.0, precision=3,
                             description="Interest threshold of the segmentation kept")
    added_loops: IntProperty(name="Added Loops", default=0,
                             description="Boundary loops added from the other thresholds tried")
    model: StringProperty(name="Model", default="")
    num_loose_vertices: IntProperty(name="Loose Vertices", default=0)
    warnings: StringProperty(name="Warnings", default="")
    has_skeleton: BoolProperty(default=False)
    num_bones: IntProperty(name="Bones", default=0)
    error_percent: FloatProperty(name="Error", default=0.0, precision=3)
    max_error_percent: FloatProperty(name="Largest Error", default=0.0, precision=3)
    articulated: BoolProperty(default=False)
    skeleton_seconds: FloatProperty(name="Time", default=0.0, precision=2)
    frame_start: IntProperty(default=0)
    frame_end: IntProperty(default=0)
    baked: BoolProperty(default=False)


classes = (MESHSEG_PG_settings, MESHSEG_PG_result)


def register_properties():
    bpy.types.Scene.meshseg = PointerProperty(type=MESHSEG_PG_settings)
    bpy.types.Object.meshseg_result = PointerProperty(type=MESHSEG_PG_result)


def unregister_properties():
    del bpy.types.Object.meshseg_result
    del bpy.types.Scene.meshseg
