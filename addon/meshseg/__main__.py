"""Command line: python3 -m meshseg {train,classify} ... (plain python3, outside Blender)."""

import argparse
import os
import sys
import time

import numpy as np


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
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (ValueError, RuntimeError, OSError) as e:
        print(f"meshseg {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    if __package__ in (None, ""):
        sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    sys.exit(main())
