"""The add-on under test: the one tests/blender/run_in_blender.py installed from a built zip
(MESHSEG_ADDON_MODULE names it: "meshseg" for the legacy zip, "bl_ext.user_default.meshseg" for
the 4.2+ extension), or, when no zip was installed, the checkout's addon/meshseg."""

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ADDON = os.path.join(ROOT, "addon")
if not os.environ.get("MESHSEG_ADDON_ZIP") and ADDON not in sys.path:
    sys.path.insert(0, ADDON)

import pytest  # noqa: E402


@pytest.fixture(scope="module")
def meshseg_addon():
    """The add-on enabled for a test module, disabled again after it."""
    import addon_utils
    import bpy

    from addon_helpers import ADDON_MODULE

    module = addon_utils.enable(ADDON_MODULE, default_set=True)
    assert module is not None
    assert hasattr(bpy.types, "MESHSEG_OT_segment") and hasattr(bpy.types, "MESHSEG_OT_extract_skeleton")
    yield module
    addon_utils.disable(ADDON_MODULE, default_set=True)
