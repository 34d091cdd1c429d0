"""Settings shown in the panel (per scene) and the last result (per object).

The segmentation options are declared once in `SegmentOptions` and mixed into both the scene
settings and the operator, so the panel and `bpy.ops.meshseg.segment(...)` take the same names.
Defaults come from the C++ options struct (SPEC: never typed twice)."""

import bpy
from bpy.props import BoolProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from .. import animation, segmentation

_DEFAULTS = segmentation.segmentation_option_defaults()
_SKELETON_DEFAULTS = animation.skeleton_option_defaults()


# {option: one line of help} of the library's options, as the C++ option tables give them.
_HELP = {**segmentation.segmentation_option_help(), **animation.skeleton_option_help()}


def _describe(option, fallback, *more):
    """A tooltip: the library's help of `option` (else `fallback`), then the unit and what
    raising the value changes. Blender adds no full stop at the end, so none is given."""
    first = _HELP.get(option) or fallback
    sentences = [first[:1].upper() + first[1:]] + list(more)
    return ". ".join(text.rstrip(". ") for text in sentences)


def _levels_text(reference):
    """Which thresholds Auto Level tries (the library's default levels), around `reference`
    (how the text names Threshold)."""
    tried = segmentation.level_thresholds(threshold=0.0)
    step = tried[1] - tried[0]
    return (f"{len(tried)} thresholds {step:.2g} apart, from {-tried[0]:.2g} below {reference} to "
            f"{tried[-1]:.2g} above it")


def _fraction_text(value):
    """'fraction of the bounding-box diagonal (0.03 = 3%)' for a default of 0.03."""
    return f"fraction of the bounding-box diagonal ({value:g} = {100 * value:g}%)"


_SNAKE_UNIT = ("Unit: energy per few mean edge lengths of boundary, against the learned term "
               "in [0, 1] per vertex")

class SegmentOptions:
    threshold: FloatProperty(
        name="Threshold",
        description=_describe(
            "threshold", "edges whose learned boundary value H exceeds this form interest regions",
            "Unit: H, the learned boundary value in [-1, 1]",
            "Raising it keeps fewer, stronger interest regions: fewer segments",
            f"With Auto Level, Segment tries {_levels_text('it')}"),
        default=_DEFAULTS["threshold"], min=-1.0, max=1.0, step=5, precision=3,
    )
    auto_level: BoolProperty(
        name="Auto Level",
        description=(f"Try {_levels_text('Threshold')}, keep the segmentation whose boundaries carry "
                     "the most boundary evidence and add the strong loops of the others. On: "
                     "slower, usually better boundaries; off: one segmentation at Threshold "
                     "exactly"),
        default=_DEFAULTS["levels"] > 1,
    )
    model_path: StringProperty(
        name="Model",
        description="Boundary model file (JSON, from `python -m meshseg train`); empty = the "
        "add-on preference, or the shipped model",
        subtype='FILE_PATH', default="",
    )
    snake_alpha: FloatProperty(
        name="Snake Alpha",
        description=_describe(
            "snake_alpha", "weight of the snake's elasticity (boundary length) term", _SNAKE_UNIT,
            "Raising it makes boundaries shorter and tighter, following the learned boundary "
            "value less"),
        default=_DEFAULTS["snake_alpha"], min=0.0, soft_max=1.0,
    )
    snake_beta: FloatProperty(
        name="Snake Beta",
        description=_describe(
            "snake_beta", "weight of the snake's bending (curvature) term", _SNAKE_UNIT,
            "Raising it makes boundaries smoother and straighter, following the learned "
            "boundary value less"),
        default=_DEFAULTS["snake_beta"], min=0.0, soft_max=1.0,
    )
    mark_seams: BoolProperty(
        name="Mark Seams",
        description="Mark the segment boundaries as UV seams. User seams are kept; seams from "
        "an earlier run are replaced. Off: the seams of an earlier run are removed",
        default=False,
    )
    use_interest_edges: BoolProperty(
        name="Use Interest Edges",
        description="Add the mesh's painted interest edges (Add Interest Edges) as extra "
        "interest regions: a likely boundary where the learned value alone finds none",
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
        description="Fit the scene's frame range (Output properties). Off: the Start and End "
        "below",
        default=True,
    )
    frame_start: IntProperty(
        name="Start",
        description="First frame fitted, in scene frames; the rest pose of the armature",
        default=1)
    frame_end: IntProperty(
        name="End",
        description="Last frame fitted, in scene frames. Raising it fits more motion: slower, "
        "and frames past the end of a cache repeat its last one",
        default=250)
    step: IntProperty(
        name="Step",
        description="Compute the learned boundary value on every n-th frame, in frames (the rig "
        "is fitted to every frame). Raising it is faster but may miss joints that bend only "
        "between the frames looked at",
        default=1, min=1, soft_max=10,
    )
    auto_threshold: BoolProperty(
        name="Automatic Threshold",
        description="Choose the threshold from the boundary value merged over the frames (a "
        "fixed share of its strongest edges become interest edges). Off: use Threshold",
        default=True,
    )
    skeleton_threshold: FloatProperty(
        name="Threshold",
        description=_describe(
            "threshold", "edges whose learned boundary value H exceeds this form interest regions",
            "Here H is the maximum over the frames. Unit: H, in [-1, 1]",
            "Raising it keeps fewer, stronger interest regions: fewer segments and bones"),
        default=_DEFAULTS["threshold"], min=-1.0, max=1.0, step=5, precision=3,
    )
    skeleton_model_path: StringProperty(
        name="Model",
        description="Boundary model file (JSON, from `python -m meshseg train`); empty = the "
        "add-on preference, or the shipped model",
        subtype='FILE_PATH', default="",
    )
    refine_weights: BoolProperty(
        name="Refine Weights",
        description=_describe(
            "refine_weights", "fit the weights near the joints to the frames by least squares",
            "On: the rig reproduces the animation more closely; off: quicker, geometric blend "
            "only"),
        default=_SKELETON_DEFAULTS["refine_weights"],
    )
    root_bone: BoolProperty(
        name="Root Bone",
        description=_describe(
            "root_bone", "add a non-deforming bone 'root' at the volume centre",
            "On: posing it moves the whole figure; off: the root segment's bone is the root"),
        default=_SKELETON_DEFAULTS["root_bone"],
    )
    blend_width: FloatProperty(
        name="Blend Width",
        description=_describe(
            "blend_width", "width of the weight blend on each side of a joint",
            "Unit: " + _fraction_text(_SKELETON_DEFAULTS["blend_width"]),
            "Raising it gives softer, wider bends at the joints; 0 = rigid parts"),
        default=_SKELETON_DEFAULTS["blend_width"], min=0.0, soft_max=0.2, precision=3,
    )
    rigid_tolerance: FloatProperty(
        name="Rigid Merge",
        description=_describe(
            "rigid_tolerance", "merge neighbouring segments that move as one within this",
            "Unit: RMS rigid-fit residual, " + _fraction_text(_SKELETON_DEFAULTS["rigid_tolerance"]),
            "Raising it merges more segments: fewer bones; 0 = keep every segment"),
        default=_SKELETON_DEFAULTS["rigid_tolerance"], min=0.0, soft_max=0.05, precision=4,
    )
    bake_keys: BoolProperty(
        name="Bake Keys",
        description="Key the bones on every frame so that the armature alone reproduces the "
        "animation. Off: the rig stays at rest, for animating by hand",
        default=True,
    )
    connect_bones: BoolProperty(
        name="Connect Bones",
        description="Connect a bone to its parent where its head is the parent's tail. On: "
        "easier to pose by hand, but a connected bone cannot translate, so the baked motion "
        "is a little less exact",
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
                       rigid_tolerance=self.rigid_tolerance, root_bone=self.root_bone)
        if not self.auto_threshold:
            options["threshold"] = self.skeleton_threshold
        return options

    def copy_skeleton_options_to(self, target):
        for name in SkeletonOptions.__annotations__:
            setattr(target, name, getattr(self, name))


class MESHSEG_PG_settings(SegmentOptions, SkeletonOptions, bpy.types.PropertyGroup):
    """Scene.meshseg: what the sidebar panel edits."""


class MESHSEG_PG_result(bpy.types.PropertyGroup):
    """Object.meshseg_result: summary of the last Segment and the last Extract Skeleton run on
    the object (each has its own fields: the panel shows both)."""

    has_segmentation: BoolProperty(
        default=False, description="Segment Mesh wrote a segmentation on this object")
    num_segments: IntProperty(name="Segments", default=0,
                              description="Segments of the last Segment Mesh")
    seconds: FloatProperty(name="Time", default=0.0, unit='TIME_ABSOLUTE', precision=2,
                           description="Wall time of the last Segment Mesh, in seconds")
    frame: IntProperty(name="Frame", default=0,
                       description="Scene frame the last Segment Mesh read the mesh at")
    threshold: FloatProperty(name="Threshold", default=0.0, precision=3,
                             description="Interest threshold of the segmentation kept (H, in "
                             "[-1, 1])")
    added_loops: IntProperty(name="Added Loops", default=0,
                             description="Boundary loops added from the other thresholds tried")
    model: StringProperty(name="Model", default="",
                          description="Boundary model file the last Segment Mesh used")
    num_loose_vertices: IntProperty(
        name="Loose Vertices", default=0,
        description="Vertices in no face that joined the nearest segment")
    warnings: StringProperty(name="Warnings", default="",
                             description="Warnings of the last Segment Mesh, '; ' between them")
    has_skeleton: BoolProperty(
        default=False, description="Extract Skeleton rigged this object (or this is its copy)")
    skeleton_segments: IntProperty(name="Segments", default=0,
                                   description="Segments of the last Extract Skeleton (one "
                                   "bone each)")
    num_bones: IntProperty(name="Bones", default=0,
                           description="Bones of the rig Extract Skeleton made (one per segment)")
    error_percent: FloatProperty(
        name="Error", default=0.0, precision=3,
        description="RMS distance between the rigged and the source animation over all "
        "vertices and frames, % of the bounding-box diagonal")
    max_error_percent: FloatProperty(
        name="Largest Error", default=0.0, precision=3,
        description="Largest distance of a vertex in a frame, % of the bounding-box diagonal")
    articulated: BoolProperty(
        default=False, description="The rig reproduces the motion (an articulated motion, not "
        "cloth or a soft deformation)")
    skeleton_seconds: FloatProperty(name="Time", default=0.0, precision=2,
                                    description="Wall time of the last Extract Skeleton, in "
                                    "seconds")
    frame_start: IntProperty(default=0, description="First frame the rig was fitted to")
    frame_end: IntProperty(default=0, description="Last frame the rig was fitted to")
    baked: BoolProperty(default=False, description="The bones were keyed on every frame")
    skeleton_warnings: StringProperty(name="Warnings", default="",
                                      description="Warnings of the last Extract Skeleton, '; ' "
                                      "between them")


class MESHSEG_PG_progress(bpy.types.PropertyGroup):
    """WindowManager.meshseg_progress: the running modal operator's progress, for the panel
    (set by worker.py on the main thread; not saved with the file)."""

    running: BoolProperty(default=False, description="A meshseg operator is running")
    fraction: FloatProperty(name="Progress", default=0.0, min=0.0, max=1.0, subtype='FACTOR',
                            description="Share of the work done (Esc cancels)")
    title: StringProperty(default="", description="Which operator is running (e.g. Skeleton "
                          "extraction)")
    message: StringProperty(default="", description="What the running operator is doing now")


classes = (MESHSEG_PG_settings, MESHSEG_PG_result, MESHSEG_PG_progress)


def register_properties():
    bpy.types.Scene.meshseg = PointerProperty(type=MESHSEG_PG_settings)
    bpy.types.Object.meshseg_result = PointerProperty(type=MESHSEG_PG_result)
    bpy.types.WindowManager.meshseg_progress = PointerProperty(type=MESHSEG_PG_progress)


def unregister_properties():
    del bpy.types.WindowManager.meshseg_progress
    del bpy.types.Object.meshseg_result
    del bpy.types.Scene.meshseg
