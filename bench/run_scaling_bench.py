#!/usr/bin/python3
"""Cost against size: per-stage seconds, peak memory and growth exponents of segmentation over a subdivision series and of the skeleton over a frame/vertex series.

Segmentation series: a shared Princeton model (284.off, the armadillo, 25k vertices) and the
same mesh subdivided (each triangle into 4 at its edge midpoints) x4, x16, x64 faces, written
to a temporary folder. Per size, in a fresh process: load, the features and H (as segment()
computes them, together: "features" includes H; each criterion: curvature, global curvature,
shape diameter, edge assembly and H), segment(), write, and the process's peak memory
(VmHWM); wall and CPU seconds of each, and segment()'s stages (summed over the levels).
--features-only: load, the features (the #E by 33 matrix) and H apart, no segment().

Animation series: the shared sequences (crane 10k vertices x 175 frames, pdance 7k x 201), the
crane at a quarter, half and all of its frames, and a synthetic 100k-vertex x 250-frame sequence
(the armadillo subdivided x4, its upper half bending about a horizontal axis, smoothly blended
over a band), written as a PC2 cache. Per sequence: load, reference features, per-frame features,
segmentation, skeleton and rig, total, peak memory.

The growth exponent between two sizes is log(t2 / t1) / log(n2 / n1) (1 = linear).

Usage: bench/run_scaling_bench.py [--sizes 1,4,16,64] [--features-only] [--timeout S]
                                  [--series mesh,animation] [--addon DIR] [--json FILE]
                                  [--labels DIR]
--addon: the meshseg package folder to time (default: this worktree's addon/), e.g. a baseline
build for before/after figures. --labels DIR: a first run writes the labels of each size
there, a later one (another build) prints its Rand index against them. Build first (scripts/setup.sh). A benchmark, not a test.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(os.path.dirname(ROOT), "shared", "data")
ARMADILLO = os.path.join(SHARED, "princeton-seg", "off", "284.off")
ANIMATIONS = os.path.join(SHARED, "animations")

MESH_STAGES = ["load", "curvature", "global_curvature", "shape_diameter", "edge_assembly",
               "features", "H", "segment", "write", "total"]
# Process CPU seconds of the same stages (both cores: up to twice the wall time).
MESH_CPU_STAGES = ["load_cpu", "features_cpu", "H_cpu", "segment_cpu", "write_cpu", "total_cpu"]
# segment()'s own stages (Segmentation.seconds), each summed over the levels.
SEGMENT_STAGES = ["regions", "thinning", "completion", "snake", "labels"]
ANIM_STAGES = ["load", "reference_features", "frame_features", "segmentation", "skeleton_rig",
               "rig", "total"]
# Process CPU seconds of the same stages (both cores: up to twice the wall time).
ANIM_CPU_STAGES = ["load_cpu", "reference_features_cpu", "frame_features_cpu", "segmentation_cpu",
                   "skeleton_rig_cpu", "total_cpu"]


# --------------------------------------------------------------------------------------------
# Meshes


def read_off(path):
    """V, F of a triangle OFF file (the Princeton layout: header, counts, vertices, faces)."""
    with open(path) as f:
        tokens = f.read().split()
    assert tokens[0] == "OFF"
    nv, nf = int(tokens[1]), int(tokens[2])
    V = np.array(tokens[4:4 + 3 * nv], dtype=np.float64).reshape(nv, 3)
    F = np.array(tokens[4 + 3 * nv:4 + 3 * nv + 4 * nf], dtype=np.int64).reshape(nf, 4)
    assert (F[:, 0] == 3).all(), "triangles only"
    return V, F[:, 1:]


def write_off(path, V, F):
    with open(path, "w") as out:
        out.write(f"OFF\n{len(V)} {len(F)} 0\n")
        np.savetxt(out, V, fmt="%.9g")
        np.savetxt(out, np.column_stack([np.full(len(F), 3), F]), fmt="%d")


def subdivide(V, F):
    """Each triangle into 4 at its edge midpoints (orientation kept)."""
    corners = np.stack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], axis=1).reshape(-1, 2)
    keys = np.sort(corners, axis=1)
    unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    mid = len(V) + inverse.reshape(-1, 3)  # midpoint of (0,1), (1,2), (2,0) of every face
    V2 = np.vstack([V, 0.5 * (V[unique[:, 0]] + V[unique[:, 1]])])
    a, b, c = F[:, 0], F[:, 1], F[:, 2]
    ab, bc, ca = mid[:, 0], mid[:, 1], mid[:, 2]
    F2 = np.vstack([np.column_stack([a, ab, ca]), np.column_stack([ab, b, bc]),
                    np.column_stack([ca, bc, c]), np.column_stack([ab, bc, ca])])
    return V2, F2


def subdivision_series(folder, factors):
    """{factor: path} of 284.off subdivided to factor x its faces (1, 4, 16, 64)."""
    V, F = read_off(ARMADILLO)
    paths, factor = {}, 1
    while factor <= max(factors):
        if factor in factors:
            if factor == 1:
                paths[1] = ARMADILLO
            else:
                paths[factor] = os.path.join(folder, f"284_x{factor}.off")
                write_off(paths[factor], V, F)
        V, F = subdivide(V, F)
        factor *= 4
    return paths


def bending_sequence(V, frames, max_angle_degrees=60.0):
    """(frames, #V, 3) float32: the part above the middle height bends about a horizontal axis
    through the middle, blended over a band of 10% of the height (a rigid-part motion)."""
    lo, hi = V.min(0), V.max(0)
    axis_dim = int(np.argmax(hi - lo))  # the long axis is "up"
    side_dim = (axis_dim + 1) % 3
    centre = 0.5 * (lo + hi)
    height = hi[axis_dim] - lo[axis_dim]
    s = (V[:, axis_dim] - centre[axis_dim]) / (0.1 * height)
    w = np.clip(0.5 + 0.5 * s, 0.0, 1.0)
    w = w * w * (3 - 2 * w)  # smoothstep
    out = np.empty((frames, len(V), 3), dtype=np.float32)
    rel = V - centre
    i, j = axis_dim, 3 - axis_dim - side_dim  # rotate in the (up, depth) plane
    for k in range(frames):
        angle = math.radians(max_angle_degrees) * math.sin(2 * math.pi * k / frames)
        c, sn = math.cos(angle), math.sin(angle)
        rotated = rel.copy()
        rotated[:, i] = c * rel[:, i] - sn * rel[:, j]
        rotated[:, j] = sn * rel[:, i] + c * rel[:, j]
        out[k] = centre + (1 - w)[:, None] * rel + w[:, None] * rotated
    return out


def write_pc2(path, frames):
    import struct
    with open(path, "wb") as out:
        out.write(struct.pack("<12siiffi", b"POINTCACHE2\0", 1, frames.shape[1], 0.0, 1.0,
                              frames.shape[0]))
        out.write(np.ascontiguousarray(frames, dtype="<f4").tobytes())


# --------------------------------------------------------------------------------------------
# Children: one process per size, stage lines flushed as they finish (a timeout keeps them).


def peak_memory_gb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024 ** 2
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024 ** 2


def emit(key, value):
    print(f"{key} {value}", flush=True)


def child_mesh(path, features_only, out_dir, labels_path=None):
    from meshseg.features import edge_features
    from meshseg.mesh import load_mesh
    from meshseg.model import load_model
    from meshseg.segmentation import Segmenter, write_seg

    start, start_cpu = time.perf_counter(), time.process_time()
    marks = {}

    def begin():
        marks["t"], marks["c"] = time.perf_counter(), time.process_time()

    def end(stage):  # wall seconds, and the process's CPU seconds (both cores) as stage_cpu
        emit(stage, time.perf_counter() - marks["t"])
        emit(stage + "_cpu", time.process_time() - marks["c"])

    model = load_model(None)
    begin()
    mesh = load_mesh(path)
    end("load")
    emit("vertices", len(mesh.V))
    emit("faces", len(mesh.F))
    if features_only:
        begin()
        features = edge_features(mesh.V, mesh.F)
        end("features")
        for stage, seconds in features.seconds.items():
            emit(stage, seconds)
        begin()
        model.evaluate(features.features)
        end("H")
        del features
    else:
        # As segment() does it: features and H together, block by block ("features" includes H).
        begin()
        segmenter = Segmenter(mesh.V, mesh.F, model=model)
        end("features")
        for stage, seconds in segmenter.feature_seconds.items():
            emit(stage, seconds)
    emit("peak_gb", peak_memory_gb())
    if not features_only:
        begin()
        result = segmenter.segment()
        end("segment")
        for stage in SEGMENT_STAGES:  # summed over the levels (which run in parallel)
            emit("seg_" + stage, result.seconds.get(stage, 0.0))
        begin()
        write_seg(os.path.join(out_dir, "out.seg"), result.face_labels)
        end("write")
        if labels_path:
            write_seg(labels_path, result.face_labels)
        emit("segments", result.num_segments)
    emit("total", time.perf_counter() - start)
    emit("total_cpu", time.process_time() - start_cpu)
    emit("peak_gb", peak_memory_gb())


def child_animation(mesh_path, frames_path, max_frames):
    from meshseg import animation
    from meshseg.animation_io import load_sequence

    start, start_cpu = time.perf_counter(), time.process_time()
    t = time.perf_counter()
    F, frames = load_sequence(mesh_path, frames_path)
    if max_frames:
        frames = np.ascontiguousarray(frames[:max_frames])
    emit("load", time.perf_counter() - t)
    emit("load_cpu", time.process_time() - start_cpu)
    emit("vertices", frames.shape[1])
    emit("frames", frames.shape[0])
    # Process CPU at the first progress message of each stage.
    stage_of = {"boundary function of the reference frame": "reference_features",
                "boundary function": "frame_features",
                "segmentation of the reference frame": "segmentation",
                "skeleton and rig": "skeleton_rig", "done": "done"}
    marks = {}

    def progress(fraction, message):
        stage = stage_of.get(message, stage_of.get(message.split(",")[0]))
        marks.setdefault(stage, time.process_time())

    result = animation.extract_skeleton(F, frames, progress=progress)
    order = [k for k in stage_of.values() if k in marks]
    for a, b in zip(order, order[1:]):
        emit(a + "_cpu", marks[b] - marks[a])
    s = result.seconds
    emit("reference_features", s.get("reference_features", 0.0))
    emit("frame_features", s.get("frame_features", 0.0))
    emit("segmentation", s.get("segmentation", 0.0))
    emit("skeleton_rig", sum(s.get(k, 0.0) for k in ("merge", "split", "skeleton", "rig")))
    emit("rig", s.get("rig", 0.0))
    emit("segments", result.num_segments)
    emit("error_percent", result.error_percent)
    emit("total", time.perf_counter() - start)
    emit("total_cpu", time.process_time() - start_cpu)
    emit("peak_gb", peak_memory_gb())


def run_child(argv, addon, timeout):
    env = dict(os.environ, PYTHONPATH=addon)
    command = [sys.executable, os.path.abspath(__file__)] + argv
    start = time.perf_counter()
    try:
        out = subprocess.run(command, env=env, capture_output=True, text=True, timeout=timeout)
        stdout, failed = out.stdout, out.returncode != 0
        if failed:
            sys.stderr.write(out.stderr[-2000:])
    except subprocess.TimeoutExpired as e:
        stdout = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
        failed = f"timeout after {timeout:.0f} s"
    values = {}
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) == 2:
            try:
                values[parts[0]] = float(parts[1])
            except ValueError:
                pass
    values["wall"] = time.perf_counter() - start
    if failed:
        values["failed"] = failed if isinstance(failed, str) else "failed"
    return values


# --------------------------------------------------------------------------------------------
# Tables


def rand_index(a, b):
    """Rand index of two face labellings (pairs of faces on which they agree), by counts."""
    if len(a) != len(b):
        return 0.0
    n = len(a)
    _, joint = np.unique(np.stack([a, b], axis=1), axis=0, return_counts=True)
    _, ca = np.unique(a, return_counts=True)
    _, cb = np.unique(b, return_counts=True)
    pairs = lambda c: float((c.astype(np.float64) * (c - 1) / 2).sum())  # noqa: E731
    total = n * (n - 1) / 2
    return 1.0 - (pairs(ca) + pairs(cb) - 2 * pairs(joint)) / total if total else 1.0


def exponent(t1, t2, n1, n2):
    if not (t1 and t2 and t1 > 0 and t2 > 0) or n1 == n2:
        return None
    return math.log(t2 / t1) / math.log(n2 / n1)


def print_table(rows, stages, size_key, title):
    print(f"\n{title}")
    header = f"{'name':<14} {size_key:>10} " + " ".join(f"{s[:12]:>12}" for s in stages) + \
        f" {'peak GB':>8}"
    print(header)
    for name, r in rows:
        cells = " ".join(f"{r[s]:12.3f}" if s in r else f"{'-':>12}" for s in stages)
        note = f"  ({r['failed']})" if "failed" in r else ""
        print(f"{name:<14} {int(r.get(size_key, 0)):>10} {cells} {r.get('peak_gb', 0):8.2f}{note}")
    for (n1, r1), (n2, r2) in zip(rows, rows[1:]):
        cells = []
        for s in stages:
            e = exponent(r1.get(s), r2.get(s), r1.get(size_key), r2.get(size_key))
            cells.append(f"{e:12.2f}" if e is not None else f"{'-':>12}")
        print(f"{'exp ' + n1 + '>' + n2:<25} " + " ".join(cells))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1,4,16,64",
                        help="subdivision factors (faces x 1, 4, 16, 64); default all")
    parser.add_argument("--features-only", action="store_true",
                        help="load, features and H only (no segment() or write)")
    parser.add_argument("--timeout", type=float, default=1800.0,
                        help="seconds per size before it is stopped; default 1800")
    parser.add_argument("--series", default="mesh,animation", help="mesh, animation or both")
    parser.add_argument("--animation-sizes", default="crane,pdance,crane/4,crane/2,synthetic",
                        help="sequences of the animation series (name or name/divisor of frames)")
    parser.add_argument("--addon", default=os.path.join(ROOT, "addon"),
                        help="folder holding the meshseg package to time")
    parser.add_argument("--json", help="also write the figures to this JSON file")
    parser.add_argument("--labels", help="folder: write each size's face labels there (x1.seg, "
                        "x4.seg, ...) and, for the sizes it already holds, print the Rand index "
                        "of the new labels against them (1 = identical)")
    parser.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args()

    if args.child:
        kind = args.child[0]
        if kind == "mesh":
            child_mesh(args.child[1], args.features_only, args.child[2],
                       args.child[3] if len(args.child) > 3 else None)
        else:
            child_animation(args.child[1], args.child[2], int(args.child[3]))
        return 0

    report = {"addon": args.addon}
    with tempfile.TemporaryDirectory(prefix="meshseg-scaling-") as folder:
        if "mesh" in args.series:
            factors = [int(s) for s in args.sizes.split(",")]
            paths = subdivision_series(folder, factors)
            rows = []
            if args.labels:
                os.makedirs(args.labels, exist_ok=True)
            for factor in factors:
                argv = ["--child", "mesh", paths[factor], folder]
                new_labels = os.path.join(folder, f"x{factor}.seg")
                if args.labels:
                    argv.append(new_labels)
                if args.features_only:
                    argv.insert(0, "--features-only")
                r = run_child(argv, args.addon, args.timeout)
                if args.labels and os.path.exists(new_labels):
                    kept = os.path.join(args.labels, f"x{factor}.seg")
                    if os.path.exists(kept):
                        r["rand_index"] = rand_index(np.loadtxt(kept, dtype=np.int64),
                                                     np.loadtxt(new_labels, dtype=np.int64))
                    else:
                        os.replace(new_labels, kept)
                rows.append((f"284 x{factor}", r))
                print(f"284 x{factor}: " + ", ".join(f"{k} {v:.3f}" if isinstance(v, float) else
                                                    f"{k} {v}" for k, v in r.items()), flush=True)
            print_table(rows, MESH_STAGES, "vertices", "segmentation series (seconds)")
            print_table(rows, MESH_CPU_STAGES, "vertices",
                        "segmentation series (process CPU seconds)")
            print_table(rows, ["segment", "segment_cpu"] + ["seg_" + s for s in SEGMENT_STAGES],
                        "vertices", "segment() stages (seconds; stages summed over the levels)")
            report["mesh"] = dict(rows)
        if "animation" in args.series:
            rows = []
            for spec in args.animation_sizes.split(","):
                name, _, divisor = spec.partition("/")
                if name == "synthetic":
                    V, F = read_off(ARMADILLO)
                    V, F = subdivide(V, F)
                    mesh_path = os.path.join(folder, "synthetic.off")
                    write_off(mesh_path, V, F)
                    frames_path = os.path.join(folder, "synthetic.pc2")
                    write_pc2(frames_path, bending_sequence(V, 250))
                    total_frames = 250
                else:
                    mesh_path = os.path.join(ANIMATIONS, name, f"{name}.obj")
                    frames_path = os.path.join(ANIMATIONS, name, f"{name}.pc2")
                    with open(frames_path, "rb") as f:
                        total_frames = int(np.frombuffer(f.read(32)[28:32], "<i4")[0])
                keep = total_frames // int(divisor) if divisor else 0
                r = run_child(["--child", "animation", mesh_path, frames_path, str(keep)],
                              args.addon, args.timeout)
                rows.append((spec, r))
                print(f"{spec}: " + ", ".join(f"{k} {v:.3f}" if isinstance(v, float) else
                                             f"{k} {v}" for k, v in r.items()), flush=True)
            print_table(rows, ANIM_STAGES, "vertices", "animation series (seconds)")
            print_table(rows, ANIM_CPU_STAGES, "vertices", "animation series (process CPU seconds)")
            frame_rows = [(n, dict(r, vf=r.get("vertices", 0) * r.get("frames", 0)))
                          for n, r in rows]
            print_table(frame_rows, ["frame_features", "total"], "vf",
                        "animation, against vertices x frames")
            report["animation"] = dict(rows)
    if args.json:
        with open(args.json, "w") as out:
            json.dump(report, out, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
