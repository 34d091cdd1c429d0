"""What the headless batch scripts (segment_blend.py, rig_animation.py) share: enabling the
meshseg add-on, as installed if it is, else from this checkout."""

import os
import sys

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def ensure_addon(operator_class, script_name):
    """Enable meshseg unless bpy.types already has operator_class; SystemExit when it fails."""
    if hasattr(bpy.types, operator_class):
        return
    import addon_utils

    if not any(module.__name__ == "meshseg" for module in addon_utils.modules()):
        sys.path.insert(0, os.path.join(ROOT, "addon"))
    addon_utils.enable("meshseg", default_set=True)
    if not hasattr(bpy.types, operator_class):
        raise SystemExit(f"{script_name}: the meshseg add-on could not be enabled (see above)")
