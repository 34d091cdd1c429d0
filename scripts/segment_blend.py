"""Segment one mesh object of a .blend file in headless Blender, for batch use.

    blender -b FILE.blend --python scripts/segment_blend.py -- --object NAME --out OUT.blend
        [--frame F] [--threshold T] [--model MODEL.json] [--snake-alpha A] [--snake-beta B]
        [--seams] [--render OUT.png]

Runs bpy.ops.meshseg.segment on the object as evaluated at frame F (default: the file's current
frame), saves the result (vertex groups meshseg_segment_NNN, colour attribute meshseg_segments)
to OUT.blend, optionally renders a PNG with the segment colours (Workbench; from the file's camera, else
from a three-quarter view), and prints
segments and time. Exit status 1 with the operator's message when it fails.

The add-on is used as installed and enabled if it is; otherwise it is enabled from the checkout
this script lives in (its addon/ directory goes on sys.path, then addon_utils.enable("meshseg")).
"""

import argparse
import math
import os
import sys

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))

from blender_batch import ensure_addon  # noqa: E402


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="blender -b FILE.blend --python scripts/segment_blend.py --")
    parser.add_argument("--object", required=True, help="name of the mesh object")
    parser.add_argument("--out", help="where to save the segmented .blend (default: not saved)")
    parser.add_argument("--frame", type=int, help="frame to segment at (default: the file's)")
    parser.add_argument("--threshold", type=float,
                        help="segment at this threshold exactly (default: the level is chosen "
                             "automatically, Auto Level)")
    parser.add_argument("--model", help="boundary model file (default: the shipped model)")
    parser.add_argument("--snake-alpha", type=float)
    parser.add_argument("--snake-beta", type=float)
    parser.add_argument("--seams", action="store_true", help="mark the boundaries as seams")
    parser.add_argument("--render", help="render a PNG with the segment colours")
    return parser.parse_args(argv)


def select_only(obj):
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


# A three-quarter view from the front right, above (Blender's default camera): a camera at
# rest looks straight down -Z, which makes a table a disc.
THREE_QUARTER_VIEW = (math.radians(63.6), 0.0, math.radians(46.7))


def render_segments(path, obj):
    """Workbench, studio light, colour by the active colour attribute. A file without a camera
    gets one for the render only (not saved with --out): a three-quarter view framing obj."""
    scene = bpy.context.scene
    scene.render.engine = 'BLENDER_WORKBENCH'
    shading = scene.display.shading
    shading.light = 'STUDIO'
    shading.color_type = 'VERTEX'
    shading.show_object_outline = True
    scene.render.image_settings.file_format = 'PNG'
    scene.render.filepath = os.path.abspath(path)
    camera = None
    if scene.camera is None:
        camera = bpy.data.objects.new("segment_blend_camera", bpy.data.cameras.new("segment_blend_camera"))
        scene.collection.objects.link(camera)
        camera.rotation_euler = THREE_QUARTER_VIEW
        scene.camera = camera
        select_only(obj)
        bpy.ops.view3d.camera_to_view_selected()  # moves the camera along its view to frame obj
    try:
        bpy.ops.render.render(write_still=True)
    finally:
        if camera is not None:
            scene.camera = None
            data = camera.data
            bpy.data.objects.remove(camera)
            bpy.data.cameras.remove(data)
    print(f"segment_blend.py: rendered {path}")


def main():
    args = parse_args()
    ensure_addon("MESHSEG_OT_segment", "segment_blend.py")
    obj = bpy.data.objects.get(args.object)
    if obj is None:
        names = ", ".join(o.name for o in bpy.data.objects if o.type == 'MESH')
        raise SystemExit(f"segment_blend.py: no object '{args.object}' (meshes here: {names})")
    if args.frame is not None:
        bpy.context.scene.frame_set(args.frame)
    select_only(obj)
    options = {"threshold": args.threshold, "model_path": args.model, "snake_alpha": args.snake_alpha,
               "snake_beta": args.snake_beta}
    options = {k: v for k, v in options.items() if v is not None}
    if args.threshold is not None:
        options["auto_level"] = False
    try:
        bpy.ops.meshseg.segment(mark_seams=args.seams, **options)
    except RuntimeError as error:  # the operator's ERROR report
        raise SystemExit(f"segment_blend.py: {error}")
    summary = obj.meshseg_result
    print(f"segment_blend.py: '{obj.name}' frame {summary.frame}: {summary.num_segments} segments, "
          f"threshold {summary.threshold:.3g}, {summary.seconds:.2f} s")
    if args.render:
        render_segments(args.render, obj)
    if args.out:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.out), compress=True)
        print(f"segment_blend.py: saved {args.out}")


main()
