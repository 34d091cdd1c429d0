"""Blender's command line for Blender as a Python module (bpy from PyPI has no executable, so
bpy.app.binary_path is ''): what a test runs as "another headless Blender".

    VENV/bin/python bpy_blender.py -b [--factory-startup] [FILE.blend] [--python-exit-code N]
                                   [--python SCRIPT | --python-expr EXPR]... [-- ARGS]

The arguments run in order, as Blender runs them; sys.argv is the whole command line, so a
script reads its own arguments after "--". A script's exception ends the run with the
--python-exit-code status (0 without it, as in Blender), sys.exit(N) with N. bpy always starts
from factory settings: saved preferences are never loaded, with or without --factory-startup."""

import os
import runpy
import sys
import traceback

import bpy

argv = sys.argv[1:]
ours = argv[:argv.index("--")] if "--" in argv else argv
sys.argv = [sys.executable, *argv]


def leave(status):
    # As run_in_bpy.py: bpy 4.2 as a module can crash while Python finalizes (see there).
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


error_status = 0
k = 0
while k < len(ours):
    arg = ours[k]
    try:
        if arg in ("-b", "--background", "--factory-startup"):
            pass
        elif arg == "--python-exit-code":
            k += 1
            error_status = int(ours[k])
        elif arg in ("--python", "-P"):
            k += 1
            runpy.run_path(ours[k], run_name="__main__")
        elif arg == "--python-expr":
            k += 1
            exec(compile(ours[k], "<string>", "exec"), {"__name__": "__main__"})
        elif arg.endswith(".blend"):
            bpy.ops.wm.open_mainfile(filepath=arg)
        else:
            print(f"bpy_blender.py: argument {arg!r} is not one this stand-in knows", file=sys.stderr)
            leave(2)
    except SystemExit as done:
        if done.code is None or isinstance(done.code, int):
            leave(done.code or 0)
        print(done.code, file=sys.stderr)  # sys.exit("message"), as Python prints it
        leave(1)
    except Exception:
        traceback.print_exc()
        if error_status:
            leave(error_status)
    k += 1
leave(0)
