"""Run the Blender suite in Blender as a Python module (bpy from PyPI, scripts/blender_envs.sh):
VENV/bin/python tests/blender/run_in_bpy.py [pytest args]   (default: tests/blender).
Exits with pytest's status."""

import os
import runpy
import sys

# bpy first: importing it puts Blender's own modules (bmesh, addon_utils, ...) on sys.path,
# as the Blender application has them before any script runs.
import bpy  # noqa: E402,F401

HERE = os.path.dirname(os.path.abspath(__file__))
sys.argv = [os.path.join(HERE, "run_in_blender.py"), "--", *(sys.argv[1:] or [HERE])]
try:
    runpy.run_path(sys.argv[0], run_name="__main__")
    status = 0
except SystemExit as done:
    status = done.code if isinstance(done.code, int) else 1
# os._exit: bpy 4.2 as a module segfaults at interpreter exit once the add-on's property group
# was registered (bpy_class_free after Python is finalized), which would turn a pass into 139.
sys.stdout.flush()
sys.stderr.flush()
os._exit(status)
