"""What the by-hand UI scripts (ui_screenshot.py, ui_skeleton_screenshot.py) share: the add-on
enabled from this checkout, UI_CHECK lines, the 3D view, picking the meshseg sidebar tab, the
screenshot and the exit status."""

import os
import sys

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
OUT = os.path.abspath(sys.argv[sys.argv.index("--") + 1]) if "--" in sys.argv else os.getcwd()
sys.path.insert(0, os.path.join(ROOT, "addon"))
import addon_utils  # noqa: E402

addon_utils.enable("meshseg", default_set=True)
failures = []


def check(name, ok, detail=""):
    print(f"UI_CHECK {'ok' if ok else 'FAILED'}: {name} {detail}", flush=True)
    if not ok:
        failures.append(name)


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == 'VIEW_3D')
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return window, area, region


def screenshot_meshseg_tab(filename):
    """Show the meshseg sidebar tab, save a screenshot OUT/filename, then quit. No Python API
    picks a sidebar tab in 3.4: Ctrl+wheel over the sidebar steps through the tabs (Item, Tool,
    View, meshseg)."""
    window, area, _ = view3d()
    sidebar = next(r for r in area.regions if r.type == 'UI')
    x, y = sidebar.x + sidebar.width // 2, sidebar.y + sidebar.height // 2
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    for _ in range(3):
        window.event_simulate(type='WHEELDOWNMOUSE', value='PRESS', x=x, y=y, ctrl=True)
    bpy.app.timers.register(lambda: _screenshot(filename), first_interval=1.0)


def _screenshot(filename):
    window, area, region = view3d()
    path = os.path.join(OUT, filename)
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.screen.screenshot(filepath=path)
    check("screenshot written", os.path.isfile(path), path)
    bpy.app.timers.register(_quit, first_interval=0.2)


def _quit():
    if failures:
        print(f"UI_CHECK failures: {failures}", flush=True)
        os._exit(1)
    bpy.ops.wm.quit_blender()
