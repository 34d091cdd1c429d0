"""Command line: python3 -m meshseg {train,classify,segment,evaluate,skeleton,batch} ... (plain python3, outside Blender)."""

import argparse
import os
import sys
import time

import numpy as np

from .cli_options import add_evaluate_arguments, add_level_arguments, level_options


def _cmd_train(args):
    from .learning import parse_ids, train
    from .model import save_model

    ids = parse_ids(args.ids) if args.ids else None
    start = time.perf_counter()
    model = train(args.data, ids=ids, rounds=args.rounds, cache_dir=args.cache,
                  progress=not args.quiet)
    save_model(model, args.output)
    t = model.training
    print(f"trained {model.rounds} stumps on {t['num_meshes']} meshes, {t['num_edges']} edges, "
          f"{t['num_segmentations']} human segmentations in {time.perf_counter() - start:.1f} s "
          f"(fresh features {t['seconds']['features_fresh']:.1f} s, boosting "
          f"{t['seconds']['boosting']:.1f} s); training error {t['final_training_error']:.4f}")
    print(f"wrote {args.output}")
    return 0


def _cmd_classify(args):
    from .learning import classify

    start = time.perf_counter()
    mesh, edges, H = classify(args.mesh, args.model)
    write_edge_values(args.output, edges, H)
    print(f"{args.mesh}: {len(edges)} edges, {int(np.count_nonzero(H > 0))} with H > 0 "
          f"({time.perf_counter() - start:.2f} s); wrote {args.output}")
    return 0


def _cmd_segment(args):
    from .mesh import load_mesh
    from .segmentation import segment, write_colored_ply, write_seg

    start = time.perf_counter()
    mesh = load_mesh(args.mesh)
    result = segment(mesh.V, mesh.F, model=args.model, **level_options(args))
    elapsed = time.perf_counter() - start
    write_seg(args.output, result.face_labels)
    if args.ply:
        write_colored_ply(args.ply, mesh.V, mesh.F, result.face_labels)
    sizes = np.bincount(result.face_labels, minlength=result.num_segments)
    added = f" (+{result.added_loops} from other levels)" if result.added_loops else ""
    print(f"{args.mesh}: {result.num_segments} segments, {len(result.boundary_loops)} boundaries "
          f"at threshold {result.threshold:g}{added} in {elapsed:.2f} s; faces per segment: "
          f"{' '.join(map(str, sizes))}")
    for warning in result.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    print(f"wrote {args.output}" + (f" and {args.ply}" if args.ply else ""))
    return 0


def _cmd_evaluate(args):
    from .evaluation import evaluate, format_table
    from .learning import parse_ids

    ids = parse_ids(args.ids) if args.ids else None
    start = time.perf_counter()
    rows, summary = evaluate(args.data, args.out, ids=ids, model=args.model, jobs=args.jobs,
                             cache_dir=args.cache, progress=not args.quiet, **level_options(args))
    print(format_table(rows, summary))
    print(f"{len(rows)} models in {time.perf_counter() - start:.1f} s; segmentations in {args.out}")
    return 0


def _cmd_skeleton(args):
    from .animation import extract_skeleton, save_skeleton
    from .animation_io import load_sequence
    from .progress import ProgressBar

    start = time.perf_counter()
    F, frames = load_sequence(args.mesh, args.frames)
    options = {} if args.threshold is None else {"threshold": args.threshold}
    if args.quiet:
        result = extract_skeleton(F, frames, step=args.step, model=args.model, **options)
    else:
        with ProgressBar(100, "skeleton") as bar:
            def progress(fraction, message):
                bar.advance(message, steps=int(round(100 * fraction)) - bar.done)
            result = extract_skeleton(F, frames, step=args.step, model=args.model,
                                      progress=progress, **options)
    out = os.path.splitext(args.output)[0] if args.output.endswith((".json", ".npz")) else args.output
    json_path, npz_path = save_skeleton(result, out)
    print(f"{args.mesh}: {len(frames)} frames, {result.num_segments} segments, {result.num_joints} "
          f"joints, {result.num_bones} bones; rig error {result.error_percent:.2f}% of the diagonal"
          f"{'' if result.articulated else ' (NOT articulated: the rig does not explain the motion)'}"
          f" in {time.perf_counter() - start:.2f} s")
    print(f"wrote {json_path} and {npz_path}")
    return 0


def write_edge_values(path, edges, H):
    """.npz: arrays 'edges' and 'H'; anything else: text lines 'a b H' in edge order."""
    if path.endswith(".npz"):
        np.savez(path, edges=edges, H=H)
    else:
        with open(path, "w") as out:
            out.write("# vertex_a vertex_b H (boundary-edge function, positive = boundary)\n")
            for (a, b), h in zip(edges, H):
                out.write(f"{a} {b} {h:.9g}\n")


def build_parser():
    parser = argparse.ArgumentParser(prog="python3 -m meshseg", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("train", help="learn the boundary-edge function from segmented meshes")
    p.add_argument("--data", required=True, help="Princeton-layout directory (off/, seg/Benchmark/)")
    p.add_argument("--ids", help="model ids, e.g. 1-6,21-26 (default: all)")
    p.add_argument("--rounds", type=int, help="boosting rounds T (default: the C++ default)")
    p.add_argument("--cache", help="feature cache directory (default: ~/.cache/meshseg/features)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("-o", "--output", required=True, help="model file to write (JSON)")
    p.set_defaults(run=_cmd_train)

    p = sub.add_parser("classify", help="write the boundary-edge function H of every edge")
    p.add_argument("mesh", help="OFF, OBJ or PLY file")
    p.add_argument("--model", help="model file (default: the shipped model)")
    p.add_argument("-o", "--output", required=True, help="output: .npz or text 'a b H' lines")
    p.set_defaults(run=_cmd_classify)

    p = sub.add_parser("segment", help="segment a mesh into parts")
    p.add_argument("mesh", help="OFF, OBJ or PLY file")
    p.add_argument("--model", help="model file (default: the shipped model)")
    add_level_arguments(p)
    p.add_argument("-o", "--output", required=True, help="segmentation to write (.seg: a label per face)")
    p.add_argument("--ply", help="also write a PLY with segment colours")
    p.set_defaults(run=_cmd_segment)

    p = sub.add_parser("evaluate", help="segment a Princeton-layout directory and score it")
    add_evaluate_arguments(p)
    p.add_argument("--jobs", type=int, help="parallel processes (default: the number of cores)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=_cmd_evaluate)

    p = sub.add_parser("skeleton", help="kinematic skeleton and rig of an animated mesh")
    p.add_argument("mesh", help="mesh file (OBJ, OFF or PLY): connectivity and reference frame")
    p.add_argument("--frames", help="PC2 or MDD cache, or a folder of mesh frames (default: the "
                                    "mesh alone, one frame)")
    p.add_argument("--step", type=int, default=1, help="boundary function on every n-th frame")
    p.add_argument("--model", help="model file (default: the shipped model)")
    p.add_argument("--threshold", type=float,
                   help="H threshold of the merged function (default: its top quarter of edges)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("-o", "--output", required=True,
                   help="output prefix: writes PREFIX.json and PREFIX.npz")
    p.set_defaults(run=_cmd_skeleton)

    from .batch import add_batch_parser
    add_batch_parser(sub)
    return parser


def main(argv=None):
    """Run a command; a failure is one line on stderr and exit status 1 (2: bad arguments)."""
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except MemoryError as e:  # also std::bad_alloc from the native code
        detail = f" ({e})" if str(e) else ""
        _print_error(args.command, f"out of memory{detail}")
    except (ValueError, RuntimeError, OSError) as e:
        _print_error(args.command, e)
    return 1


def _print_error(command, error):
    text = " ".join(str(error).splitlines())  # one line, whatever the message holds
    print(f"meshseg {command}: error: {text}", file=sys.stderr)


if __name__ == "__main__":
    if __package__ in (None, ""):
        sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    sys.exit(main())
