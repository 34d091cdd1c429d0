"""Settings shown in the panel (per scene) and the last result (per object).

The segmentation options are declared once in `SegmentOptions` and mixed into both the scene
settings and the operator, so the panel and `bpy.ops.meshseg.segment(...)` take the same names.
Defaults come from the C++ options struct (SPEC: never typed twice)."""

import bpy
from bpy.props import BoolProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from ..segmentation import segmentation_option_defaults

_DEFAULTS = segmentation_option_defaults()


class SegmentOptions:
    threshold: FloatProperty(
        name="Threshold",
        description="Edges whose learned boundary value H exceeds this form interest regions; "
        "lower = more segments (H is in [-1, 1])",
        default=_DEFAULTS["threshold"], min=-1.0, max=1.0, step=5, precision=3,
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
        return dict(threshold=self.threshold, snake_alpha=self.snake_alpha,
                    snake_beta=self.snake_beta)

    def copy_options_to(self, target):
        for name in SegmentOptions.__annotations__:
            setattr(target, name, getattr(self, name))


class MESHSEG_PG_settings(SegmentOptions, bpy.types.PropertyGroup):
    """Scene.meshseg: what the sidebar panel edits."""


class MESHSEG_PG_result(bpy.types.PropertyGroup):
    """Object.meshseg_result: summary of the last run on the object (phase 2 adds bones and
    the reconstruction error)."""

    has_segmentation: BoolProperty(default=False)
    num_segments: IntProperty(name="Segments", default=0)
    seconds: FloatProperty(name="Time", default=0.0, unit='TIME_ABSOLUTE', precision=2)
    frame: IntProperty(name="Frame", default=0)
    threshold: FloatProperty(name="Threshold", default=0.0, precision=3)
    model: StringProperty(name="Model", default="")
    num_loose_vertices: IntProperty(name="Loose Vertices", default=0)
    warnings: StringProperty(name="Warnings", default="")


classes = (MESHSEG_PG_settings, MESHSEG_PG_result)


def register_properties():
    bpy.types.Scene.meshseg = PointerProperty(type=MESHSEG_PG_settings)
    bpy.types.Object.meshseg_result = PointerProperty(type=MESHSEG_PG_result)


def unregister_properties():
    del bpy.types.Object.meshseg_result
    del bpy.types.Scene.meshseg
