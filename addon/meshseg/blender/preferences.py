"""Add-on preferences: the default boundary model; why the add-on cannot run, when its
compiled module did not load."""

import bpy
from bpy.props import StringProperty

from .. import NATIVE_IMPORT_ERROR
from . import unavailable

# The add-on's own package: "meshseg" as a legacy add-on, "bl_ext.<repo>.meshseg" as a 4.2+
# extension. Preferences are keyed by it, so it is never typed as a literal.
ADDON_PACKAGE = __package__.rpartition(".")[0]


class MESHSEG_AddonPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_PACKAGE

    default_model_path: StringProperty(
        name="Default Model",
        description="Boundary model file (JSON) used when an operator names none; "
        "empty = the model shipped with the add-on",
        subtype='FILE_PATH',
        default="",
    )

    def draw(self, context):
        layout = self.layout
        if NATIVE_IMPORT_ERROR is not None:
            unavailable.draw_problem(layout.box(), context, NATIVE_IMPORT_ERROR)
        layout.prop(self, "default_model_path")
        if not self.default_model_path:
            layout.label(text="Using the shipped model", icon='INFO')


def addon_preferences(context):
    """The preferences, or None when the add-on was registered without addon_utils (e.g.
    sys.path + meshseg.register() in a script): then the defaults apply."""
    addon = context.preferences.addons.get(ADDON_PACKAGE)
    return addon.preferences if addon is not None else None


def resolve_model_path(context, model_path):
    """The model file to use: the operator's, else the preference, else None (shipped model).
    Blend-relative paths ("//...") are made absolute."""
    if not model_path:
        preferences = addon_preferences(context)
        model_path = preferences.default_model_path if preferences is not None else ""
    return bpy.path.abspath(model_path) if model_path else None


classes = (MESHSEG_AddonPreferences,)
