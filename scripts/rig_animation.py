"""Rig one animated mesh object of a .blend file in headless Blender, for batch use.

    blender -b FILE.blend --python scripts/rig_animation.py -- --object NAME --frames A-B
        --out OUT.blend [--step N] [--threshold T] [--model MODEL.json] [--rigid-tolerance R] [--no-bake]
        [--no-refine] [--connect] [--render OUT.png] [--json OUT.json] [--export OUT.fbx|OUT.glb ...]

Runs bpy.ops.meshseg.extract_skeleton on the object over frames A-B (its evaluated mesh per
frame: shape keys, Mesh Cache, any deformer), which adds an armature "<NAME>_rig" and a rigged
copy "<NAME>_rigged" (the source object is hidden, never changed), bakes bone keys unless
--no-bake, saves OUT.blend, optionally renders a PNG (segment colours and bones on the first,
middle and last frame), writes a JSON summary and exports the armature and the rigged copy
with their animation to FBX or glTF (--export, by the file name's extension; see
meshseg.blender.rig_export). Prints segments, bones, error and time.
Exit status 1 with the operator's message when it fails.
"""

import argparse
import json
import os
import sys

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))

from blender_batch import ensure_addon  # noqa: E402


def frame_range(text):
    try:
        start, end = (int(part) for part in text.split("-"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"frames must look like A-B (e.g. 1-24), got {text!r}")
    return start, end


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="blender -b FILE.blend --python scripts/rig_animation.py --")
    parser.add_argument("--object", required=True, help="name of the animated mesh object")
    parser.add_argument("--frames", type=frame_range, help="frame range A-B (default: the scene's)")
    parser.add_argument("--step", type=int, default=1, help="boundary function on every n-th frame")
    parser.add_argument("--out", required=True, help="where to save the rigged .blend")
    parser.add_argument("--threshold", type=float, help="fixed threshold (default: automatic)")
    parser.add_argument("--model", help="boundary model file (default: the shipped model)")
    parser.add_argument("--rigid-tolerance", type=float,
                        help="merge segments that move as one within this fraction of the diagonal (0: keep all)")
    parser.add_argument("--no-bake", action="store_true", help="do not key the bones")
    parser.add_argument("--no-refine", action="store_true", help="geometric weights only (quicker)")
    parser.add_argument("--connect", action="store_true", help="connect bones to their parents")
    parser.add_argument("--render", help="render a PNG of the result")
    parser.add_argument("--json", help="write a JSON summary")
    parser.add_argument("--export", action="append", default=[], metavar="OUT.fbx|OUT.glb|OUT.gltf",
                        help="export the armature and the rigged copy with the baked animation "
                             "(FBX or glTF, by the extension; may be given more than once)")
    return parser.parse_args(argv)


def segment_listing(copy, rig):
    """(segment vertex group, vertices in it, the bone that moves most of them) per segment of
    the rigged copy."""
    from meshseg.blender.mesh_io import SEGMENT_GROUP_PREFIX

    segments = {g.index: g.name for g in copy.vertex_groups if g.name.startswith(SEGMENT_GROUP_PREFIX)}
    bones = {g.index: g.name for g in copy.vertex_groups if g.name in rig.data.bones}
    members = {index: [] for index in segments}
    for vertex in copy.data.vertices:
        weights = {g.group: g.weight for g in vertex.groups}
        for index in segments:
            if weights.get(index, 0.0) > 0.0:
                strongest = max(bones, key=lambda b: weights.get(b, 0.0), default=None)
                members[index].append(bones.get(strongest, "-"))
    listing = []
    for index, name in sorted(segments.items(), key=lambda item: item[1]):
        names = members[index]
        bone = max(set(names), key=names.count) if names else "-"
        listing.append((name, len(names), bone))
    return listing


def main():
    args = parse_args()
    ensure_addon("MESHSEG_OT_extract_skeleton", "rig_animation.py")
    obj = bpy.data.objects.get(args.object)
    if obj is None or obj.type != 'MESH':
        names = ", ".join(o.name for o in bpy.data.objects if o.type == 'MESH')
        raise SystemExit(f"rig_animation.py: no mesh object '{args.object}' (meshes here: {names})")
    for path in args.export:
        if os.path.splitext(path)[1].lower() not in (".fbx", ".glb", ".gltf"):
            raise SystemExit(f"rig_animation.py: --export {path}: the name must end in .fbx, .glb or .gltf")
    if os.path.abspath(args.out) == os.path.abspath(bpy.data.filepath):
        raise SystemExit("rig_animation.py: --out must not be the input file")
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    options = dict(step=args.step, bake_keys=not args.no_bake, refine_weights=not args.no_refine,
                   connect_bones=args.connect)
    if args.frames:
        options.update(use_scene_range=False, frame_start=args.frames[0], frame_end=args.frames[1])
    if args.threshold is not None:
        options.update(auto_threshold=False, skeleton_threshold=args.threshold)
    if args.rigid_tolerance is not None:
        options["rigid_tolerance"] = args.rigid_tolerance
    if args.model:
        options["skeleton_model_path"] = args.model
    try:
        bpy.ops.meshseg.extract_skeleton(**options)
    except RuntimeError as error:  # the operator's ERROR report
        raise SystemExit(f"rig_animation.py: {error}")
    summary = obj.meshseg_result
    rig, copy = bpy.data.objects[f"{obj.name}_rig"], bpy.data.objects[f"{obj.name}_rigged"]
    print(f"rig_animation.py: '{obj.name}' frames {summary.frame_start}-{summary.frame_end}: "
          f"{summary.skeleton_segments} segments, {summary.num_bones} bones, error "
          f"{summary.error_percent:.3f}% of the diagonal (largest {summary.max_error_percent:.2f}%), "
          f"{'articulated' if summary.articulated else 'NOT articulated'}, "
          f"{summary.skeleton_seconds:.2f} s")
    for name, count, bone in segment_listing(copy, rig):
        print(f"rig_animation.py:   {name}: {count} vertices, bone {bone}")
    bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.out), compress=True, copy=True)
    print(f"rig_animation.py: saved {args.out}")
    if args.render:
        from meshseg.blender.rig_preview import render_rig

        start, end = summary.frame_start, summary.frame_end
        render_rig(bpy.context, copy, rig, [start, (start + end) // 2, end], args.render)
        print(f"rig_animation.py: rendered {args.render}")
    for path in args.export:
        from meshseg.blender.rig_export import export_rig

        kind = export_rig(bpy.context, obj, path)
        print(f"rig_animation.py: exported {kind} {path}")
    if args.json:
        with open(args.json, "w") as out:
            json.dump({"object": obj.name, "rig": rig.name, "rigged_copy": copy.name,
                       "frames": [summary.frame_start, summary.frame_end],
                       "segments": summary.skeleton_segments, "bones": summary.num_bones,
                       "error_percent": summary.error_percent,
                       "max_error_percent": summary.max_error_percent,
                       "articulated": summary.articulated, "seconds": summary.skeleton_seconds,
                       "warnings": summary.skeleton_warnings}, out, indent=1)


main()
