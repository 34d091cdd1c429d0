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

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ui_driver import check, screenshot_meshseg_tab, view3d  # noqa: E402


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
    bpy.app.timers.register(lambda: screenshot_meshseg_tab("panel.png"), first_interval=0.5)


bpy.app.timers.register(start_and_cancel, first_interval=2.0)
