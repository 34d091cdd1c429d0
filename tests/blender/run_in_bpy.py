"""Run the Blender suite in Blender as a Python module (bpy from PyPI, scripts/blender_envs.sh):
VENV/bin/python tests/blender/run_in_bpy.py [pytest args]   (default: tests/blender).
With MESHSEG_ADDON_ZIP (see run_in_blender.py) and no BLENDER_USER_RESOURCES, the user profile
is a new temporary directory, removed at the end. Exits with pytest's status."""

import os
import shutil
import sys
import tempfile

profile = None
if os.environ.get("MESHSEG_ADDON_ZIP") and not os.environ.get("BLENDER_USER_RESOURCES"):
    profile = tempfile.mkdtemp(prefix="meshseg-bpy-profile-")
    os.environ["BLENDER_USER_RESOURCES"] = profile  # read when bpy is imported

# bpy first: importing it puts Blender's own modules (bmesh, addon_utils, ...) on sys.path,
# as the Blender application has them before any script runs.
import bpy  # noqa: E402,F401
import runpy  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.argv = [os.path.join(HERE, "run_in_blender.py"), "--", *(sys.argv[1:] or [HERE])]
try:
    runpy.run_path(sys.argv[0], run_name="__main__")
    status = 0
except SystemExit as done:
    status = done.code if isinstance(done.code, int) else 1
    if isinstance(done.code, str):
        print(done.code, file=sys.stderr)
if profile:
    shutil.rmtree(profile, ignore_errors=True)
# os._exit: bpy 4.2 as a Python module (not 4.5, not the Blender application) can segfault
# after Python is finalized: a static destructor (~SpaceType) calls bpy_class_free, which takes
# the GIL of the finalized interpreter. Seen after Blender's own glTF exporter ran (with no
# meshseg code loaded), after uninstalling the extension, and after a test deleted the add-on's
# modules from sys.modules; never after enabling, using and disabling the add-on (each test file
# run alone with a normal exit: 0). It would turn a pass into 139.
sys.stdout.flush()
sys.stderr.flush()
os._exit(status)
