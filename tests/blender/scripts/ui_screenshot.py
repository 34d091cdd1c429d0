"""Drive the interactive UI under a virtual X server and take screenshots: the sidebar panel,
the modal Segment (worker thread) finishing, and Esc cancelling it. Not part of test.sh (it
needs Xvfb and a real window); run by hand:

    xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup --enable-event-simulate \
        blend_samples/walking_quadruped.blend --python tests/blender/scripts/ui_screenshot.py -- OUT_DIR

Prints UI_CHECK lines (cancel left the mesh unchanged; the modal run finished) and writes
OUT_DIR/panel.png. Exits non-zero when a check fails.
"""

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


def our_groups(obj):
    return [g for g in obj.vertex_groups if g.name.startswith("meshseg_segment_")]


def start_and_cancel():
    window, area, region = view3d()
    obj = bpy.context.view_layer.objects.active
    with bpy.context.temp_override(window=window, area=area, region=region):
        result = bpy.ops.meshseg.segment('INVOKE_DEFAULT')
    check("invoke starts a modal run", result == {'RUNNING_MODAL'}, str(result))
    window.event_simulate(type='ESC', value='PRESS')
    window.event_simulate(type='ESC', value='RELEASE')
    bpy.app.timers.register(lambda: after_cancel(obj), first_interval=1.5)


def after_cancel(obj):
    check("Esc cancels and leaves the mesh unchanged", not our_groups(obj) and
          "meshseg_segments" not in obj.data.attributes)
    window, area, region = view3d()
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.meshseg.segment('INVOKE_DEFAULT')
    bpy.app.timers.register(lambda: after_finish(obj), first_interval=3.0)


def after_finish(obj):
    segments = obj.meshseg_result.num_segments
    check("the modal run finishes and writes the result",
          segments > 0 and len(our_groups(obj)) == segments, f"({segments} segments)")
    window, area, region = view3d()
    space = area.spaces.active
    check("the 3D view shows the segment colours", space.shading.color_type == 'VERTEX')
    space.show_region_ui = True
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_selected()
    bpy.app.timers.register(show_meshseg_tab, first_interval=0.5)


def show_meshseg_tab():
    """No Python API picks a sidebar tab in 3.4: Ctrl+wheel over the sidebar steps through the
    tabs (Item, Tool, View, meshseg)."""
    window, area, _ = view3d()
    sidebar = next(r for r in area.regions if r.type == 'UI')
    x, y = sidebar.x + sidebar.width // 2, sidebar.y + sidebar.height // 2
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    for _ in range(3):
        window.event_simulate(type='WHEELDOWNMOUSE', value='PRESS', x=x, y=y, ctrl=True)
    bpy.app.timers.register(screenshot, first_interval=1.0)


def screenshot():
    window, area, region = view3d()
    path = os.path.join(OUT, "panel.png")
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.screen.screenshot(filepath=path)
    check("screenshot written", os.path.isfile(path), path)
    bpy.app.timers.register(quit_blender, first_interval=0.2)


def quit_blender():
    if failures:
        print(f"UI_CHECK failures: {failures}", flush=True)
        os._exit(1)
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(start_and_cancel, first_interval=2.0)
