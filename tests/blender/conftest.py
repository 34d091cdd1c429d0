import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ADDON = os.path.join(ROOT, "addon")
if ADDON not in sys.path:
    sys.path.insert(0, ADDON)

import pytest  # noqa: E402


@pytest.fixture(scope="module")
def meshseg_addon():
    """The add-on enabled from this checkout for a test module, disabled again after it."""
    import addon_utils
    import bpy

    module = addon_utils.enable("meshseg", default_set=True)
    assert module is not None
    assert hasattr(bpy.types, "MESHSEG_OT_segment") and hasattr(bpy.types, "MESHSEG_OT_extract_skeleton")
    yield module
    addon_utils.disable("meshseg", default_set=True)
