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

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ui_driver import check, screenshot_meshseg_tab, view3d  # noqa: E402

SOURCE = bpy.context.view_layer.objects.active.name


def invoke():
    window, area, region = view3d()
    with bpy.context.temp_override(window=window, area=area, region=region):
        return bpy.ops.meshseg.extract_skeleton('INVOKE_DEFAULT', step=4)


def start_and_cancel():
    view3d()[1].spaces.active.shading.color_type = 'MATERIAL'  # the factory default: grey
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
    # Not set here: the run itself shows the rigged copy in its segment colours.
    check("the 3D view shows the segment colours", area.spaces.active.shading.color_type == 'VERTEX',
          area.spaces.active.shading.color_type)
    bpy.context.scene.frame_set(8)
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_selected()
    bpy.app.timers.register(lambda: screenshot_meshseg_tab("skeleton_panel.png"), first_interval=0.5)


bpy.app.timers.register(start_and_cancel, first_interval=2.0)
