"""Run pytest inside Blender: blender -b --factory-startup --python-exit-code 1 --python
tests/blender/run_in_blender.py -- [pytest args]. Exits Blender with pytest's status.

MESHSEG_ADDON_ZIP=ZIP: first install ZIP as a user does, into this Blender's user profile,
which must then be a temporary one (BLENDER_USER_RESOURCES, or BLENDER_USER_SCRIPTS and
BLENDER_USER_CONFIG): in Blender 4.2+ the extension (Install from Disk), in older Blender the
legacy add-on (Preferences > Add-ons > Install). The tests then use that add-on, not the
checkout's (MESHSEG_ADDON_MODULE names its package). Without it: the checkout's addon/."""

import os
import sys

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXTENSION_REPO = "user_default"


def install(zip_path):
    """Install zip_path; returns the package name Blender imports the add-on as."""
    temporary = [os.environ.get(name) for name in ("BLENDER_USER_RESOURCES", "BLENDER_USER_SCRIPTS")]
    if not any(temporary):
        sys.exit("run_in_blender.py: MESHSEG_ADDON_ZIP needs a temporary user profile "
                 "(BLENDER_USER_RESOURCES or BLENDER_USER_SCRIPTS and BLENDER_USER_CONFIG)")
    if bpy.app.version >= (4, 2, 0):
        # Enabled on install, as Install from Disk does by default: that also puts the
        # extensions' site-packages (the wheel's meshseg) on sys.path, where the tests import
        # the add-on's modules from before their fixture enables it. Disabled again below.
        result = bpy.ops.extensions.package_install_files(filepath=zip_path, repo=EXTENSION_REPO,
                                                          enable_on_install=True)
        module = f"bl_ext.{EXTENSION_REPO}.meshseg"
    else:
        result = bpy.ops.preferences.addon_install(filepath=zip_path)
        module = "meshseg"
        addons = bpy.utils.user_resource('SCRIPTS', path="addons")
        if addons not in sys.path:  # Blender adds it at start only when it exists then
            sys.path.append(addons)
    if result != {'FINISHED'}:
        sys.exit(f"run_in_blender.py: installing {zip_path} gave {result}")
    if module in bpy.context.preferences.addons:
        import addon_utils

        addon_utils.disable(module, default_set=True)
    installed = bpy.utils.user_resource('EXTENSIONS' if bpy.app.version >= (4, 2, 0) else 'SCRIPTS')
    print(f"run_in_blender.py: Blender {bpy.app.version_string}: installed {os.path.basename(zip_path)} "
          f"as {module} in {installed}", flush=True)
    return module


zip_path = os.environ.get("MESHSEG_ADDON_ZIP")
if zip_path:
    os.environ["MESHSEG_ADDON_MODULE"] = install(os.path.abspath(zip_path))
else:
    os.environ.pop("MESHSEG_ADDON_MODULE", None)
    sys.path.insert(0, os.path.join(ROOT, "addon"))

import pytest  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [os.path.join(ROOT, "tests", "blender")]
os.chdir(ROOT)
# No cache dir: Blender's tests must not write into the checkout.
status = pytest.main(["-p", "no:cacheprovider", *args])
sys.exit(int(status))
