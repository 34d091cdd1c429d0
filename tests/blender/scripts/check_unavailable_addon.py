"""Run in a Blender whose user scripts dir (BLENDER_USER_SCRIPTS) holds a meshseg add-on whose
compiled module cannot load: enabling registers it, the preferences and the panel say why, every
operator's poll refuses with that message, disabling leaves nothing. Prints one JSON line
"UNAVAILABLE_RESULT {...}" for the test to read.

    blender -b --factory-startup --python-exit-code 1 --python check_unavailable_addon.py
"""

import json

import addon_utils
import bpy


class Layout:
    """Records the labels a draw() makes (a stand-in for UILayout outside a redraw)."""

    def __init__(self, texts):
        self.texts = texts

    def label(self, text="", **_):
        self.texts.append(text)

    def prop(self, *args, **_):
        pass

    def column(self, **_):
        return self

    box = row = column


class Drawn:
    def __init__(self, **attributes):
        self.__dict__.update(attributes)


module = addon_utils.enable("meshseg", default_set=True)
assert module is not None, "enable failed"
out = {"error": module.NATIVE_IMPORT_ERROR, "operators": {}}
try:
    module.load_mesh
    out["api"] = "present"
except ImportError as error:
    out["api"] = str(error)
for name in ("segment", "extract_skeleton", "clear_segmentation", "add_interest_edges",
             "clear_interest_edges"):
    operator = getattr(bpy.ops.meshseg, name)
    try:
        operator()
        out["operators"][name] = "ran"
    except RuntimeError as error:
        out["operators"][name] = str(error)
    out["poll_" + name] = operator.poll()

panel_texts, preference_texts = [], []
bpy.types.MESHSEG_PT_main.draw(Drawn(layout=Layout(panel_texts)), bpy.context)
preferences = bpy.context.preferences.addons["meshseg"].preferences
type(preferences).draw(Drawn(layout=Layout(preference_texts), default_model_path=""), bpy.context)
out["panel"], out["preferences"] = " ".join(panel_texts), " ".join(preference_texts)
addon_utils.disable("meshseg", default_set=True)
out["left_after_disable"] = sorted(n for n in dir(bpy.types) if "MESHSEG" in n.upper())
print("UNAVAILABLE_RESULT " + json.dumps(out), flush=True)
