"""The modal Extract Skeleton under a virtual X server: Esc cancels it (nothing written), a
second run finishes in the worker thread and rigs the mesh; then a screenshot of the sidebar
with the Skeleton panel and its last result. Not part of test.sh; run by hand:

    xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup --enable-event-simulate \
        blend_samples/walking_quadruped.blend --python tests/blender/scripts/ui_skeleton_screenshot.py -- OUT_DIR

Prints UI_CHECK lines and writes OUT_DIR/skeleton_panel.png. Exits non-zero when a check fails.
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
SOURCE = bpy.context.view_layer.objects.active.name


def check(name, ok, detail=""):
    print(f"UI_CHECK {'ok' if ok else 'FAILED'}: {name} {detail}", flush=True)
    if not ok:
        failures.append(name)


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == 'VIEW_3D')
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return window, area, region


def invoke():
    window, area, region = view3d()
    with bpy.context.temp_override(window=window, area=area, region=region):
        return bpy.ops.meshseg.extract_skeleton('INVOKE_DEFAULT', step=4)


def start_and_cancel():
    result = invoke()
    check("invoke starts a modal run", result == {'RUNNING_MODAL'}, str(result))
    window, _, _ = view3d()
    window.event_simulate(type='ESC', value='PRESS')
    window.event_simulate(type='ESC', value='RELEASE')
    bpy.app.timers.register(after_cancel, first_interval=1.5)


def after_cancel():
    check("Esc cancels and writes nothing", f"{SOURCE}_rig" not in bpy.data.objects)
    invoke()
    bpy.app.timers.register(after_finish, first_interval=6.0)


def after_finish():
    rig = bpy.data.objects.get(f"{SOURCE}_rig")
    check("the modal run finishes and builds the rig", rig is not None and len(rig.data.bones) > 0,
          f"({len(rig.data.bones) if rig else 0} bones)")
    window, area, region = view3d()
    area.spaces.active.show_region_ui = True
    area.spaces.active.shading.color_type = 'VERTEX'
    bpy.context.scene.frame_set(8)
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_selected()
    bpy.app.timers.register(show_meshseg_tab, first_interval=0.5)


def show_meshseg_tab():
    """No Python API picks a sidebar tab in 3.4: Ctrl+wheel over the sidebar steps through them."""
    window, area, _ = view3d()
    sidebar = next(r for r in area.regions if r.type == 'UI')
    x, y = sidebar.x + sidebar.width // 2, sidebar.y + sidebar.height // 2
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    for _ in range(3):
        window.event_simulate(type='WHEELDOWNMOUSE', value='PRESS', x=x, y=y, ctrl=True)
    bpy.app.timers.register(screenshot, first_interval=1.0)


def screenshot():
    window, area, region = view3d()
    path = os.path.join(OUT, "skeleton_panel.png")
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
