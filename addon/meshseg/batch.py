"""Batch work over a folder (python3 -m meshseg batch ...): segment a folder of meshes, rig a
folder of animated meshes, evaluate or compute the training features of a Princeton-layout
folder, one job per file, on every core through a process pool or, with a scheduler address, on a
Dask distributed cluster.

    python3 -m meshseg batch segment MESH_DIR -o OUT_DIR [--jobs N | --scheduler tcp://host:port]

Every job runs the same code wherever it runs and the features and the pipeline are
deterministic, so the outputs are identical, byte for byte, whether run locally or on a cluster.
On a cluster every worker must see the input and output folders under the same paths (a shared
file system) and import the same meshseg (e.g. PYTHONPATH=.../addon): the workers read the
inputs and write the outputs themselves, only small summaries travel back.
"""

import json
import os
import sys

from .animation_io import MESH_EXTENSIONS, natural_key
from .cli_options import add_evaluate_arguments, add_level_arguments, level_options
from .progress import Stopwatch

CACHE_EXTENSIONS = (".pc2", ".mdd")


# ---- the jobs (module level: picklable by the process pool and by Dask) ---------------------

def _set_threads(threads):
    if threads:
        from . import _native

        _native.set_max_threads(int(threads))


def segment_job(mesh_path, out_dir, model_path, options, threads=None):
    """Segment one mesh file; writes OUT_DIR/<stem>.seg. Returns a summary dict."""
    from .mesh import load_mesh
    from .segmentation import Segmenter, write_seg

    _set_threads(threads)
    timer = Stopwatch()
    mesh = load_mesh(mesh_path)
    result = Segmenter(mesh.V, mesh.F, model=model_path).segment(**options)
    out = os.path.join(out_dir, os.path.splitext(os.path.basename(mesh_path))[0] + ".seg")
    write_seg(out, result.face_labels)
    return {"input": mesh_path, "output": out, "segments": int(result.num_segments),
            "faces": int(len(mesh.F)), "warnings": list(result.warnings),
            "seconds": timer.seconds()}


def skeleton_job(mesh_path, frames_path, out_dir, model_path, step, threads=None):
    """Skeleton and rig of one animated mesh; writes OUT_DIR/<stem>.json and .npz."""
    from .animation import extract_skeleton, save_skeleton
    from .animation_io import load_sequence

    _set_threads(threads)
    timer = Stopwatch()
    F, frames = load_sequence(mesh_path, frames_path)
    result = extract_skeleton(F, frames, step=step, model=model_path)
    prefix = os.path.join(out_dir, os.path.splitext(os.path.basename(mesh_path))[0])
    json_path, _ = save_skeleton(result, prefix)
    return {"input": mesh_path, "output": json_path, "segments": int(result.num_segments),
            "frames": int(len(frames)), "error_percent": float(result.error_percent),
            "articulated": bool(result.articulated), "warnings": list(result.warnings),
            "seconds": timer.seconds()}


def evaluate_job(task, threads=None):
    """One model of `evaluate`: segment, write OUT/N.seg, score (evaluation.evaluate_one)."""
    from .evaluation import evaluate_one

    task = tuple(task)
    return evaluate_one(task[:6] + (threads,) + task[7:])


def features_job(mesh_path, cache_dir, options, threads=None):
    """The 33 features of one mesh file into the feature cache (learning.cached_mesh_features)."""
    from .learning import cached_mesh_features

    _set_threads(threads)
    timer = Stopwatch()
    mesh, edges, _, from_cache = cached_mesh_features(mesh_path, cache_dir, **options)
    return {"input": mesh_path, "edges": int(len(edges)), "from_cache": bool(from_cache),
            "seconds": timer.seconds()}


# ---- running jobs ---------------------------------------------------------------------------

def run_jobs(function, calls, jobs=None, scheduler=None, progress=None):
    """function(*args) for every args tuple of `calls`; results in the order of `calls`.

    jobs: local worker processes (default: one per core; 1 runs in this process), each with
    cores // jobs native threads. scheduler: a Dask distributed scheduler address
    ("tcp://host:port"); the jobs then run on its workers instead (jobs is ignored).
    progress: callable(done, total, result) after each finished job.
    A job's exception is raised here (the other jobs are cancelled)."""
    calls = [tuple(c) for c in calls]
    results = [None] * len(calls)
    if not calls:
        return results
    if scheduler:
        return _run_dask(function, calls, scheduler, progress)
    cores = os.cpu_count() or 1
    jobs = max(1, min(int(jobs or cores), len(calls)))
    threads = max(1, cores // jobs)
    if jobs == 1:
        for i, call in enumerate(calls):
            results[i] = function(*call, threads)
            if progress:
                progress(i + 1, len(calls), results[i])
        return results
    import concurrent.futures
    import multiprocessing

    # spawn: the native library's thread pool does not survive fork.
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(jobs, mp_context=context) as pool:
        futures = {pool.submit(function, *call, threads): i for i, call in enumerate(calls)}
        try:
            for done, future in enumerate(concurrent.futures.as_completed(futures), 1):
                results[futures[future]] = future.result()
                if progress:
                    progress(done, len(calls), results[futures[future]])
        except BaseException:
            for future in futures:
                future.cancel()
            raise
    return results


def _run_dask(function, calls, scheduler, progress):
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise RuntimeError("--scheduler needs Dask distributed: apt-get install "
                           "python3-distributed (Debian) or pip install 'dask[distributed]'") from None
    results = [None] * len(calls)
    with Client(scheduler, timeout=30) as client:
        futures = [client.submit(function, *call, None, pure=False) for call in calls]
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for done, future in enumerate(as_completed(futures), 1):
                results[index[future.key]] = future.result()
                if progress:
                    progress(done, len(calls), results[index[future.key]])
        except BaseException:
            client.cancel(futures)
            raise
    return results


# ---- what is in a folder --------------------------------------------------------------------

def mesh_files(folder):
    """Mesh files (OBJ, OFF, PLY) directly in `folder`, in natural order."""
    if not os.path.isdir(folder):
        raise ValueError(f"{folder}: not a directory")
    names = sorted((n for n in os.listdir(folder) if n.lower().endswith(MESH_EXTENSIONS)),
                   key=natural_key)
    if not names:
        raise ValueError(f"{folder}: no .obj/.off/.ply mesh files")
    return [os.path.join(folder, n) for n in names]


def sequences(folder):
    """(mesh, frames cache) pairs of a folder of animated meshes: NAME.obj|off|ply with
    NAME.pc2|mdd beside it, directly in `folder` or in its subfolders (one level)."""
    if not os.path.isdir(folder):
        raise ValueError(f"{folder}: not a directory")
    found = []
    places = [folder] + sorted((os.path.join(folder, d) for d in os.listdir(folder)
                                if os.path.isdir(os.path.join(folder, d))), key=natural_key)
    for place in places:
        names = os.listdir(place)
        caches = {os.path.splitext(n)[0]: n for n in names if n.lower().endswith(CACHE_EXTENSIONS)}
        for n in sorted(names, key=natural_key):
            stem, ext = os.path.splitext(n)
            if ext.lower() in MESH_EXTENSIONS and stem in caches:
                found.append((os.path.join(place, n), os.path.join(place, caches[stem])))
    if not found:
        raise ValueError(f"{folder}: no animated mesh (NAME.obj/.off/.ply with NAME.pc2/.mdd "
                         "beside it, in the folder or its subfolders)")
    return found


# ---- command line ---------------------------------------------------------------------------

def _reporter(quiet):
    def report(done, total, result):
        if not quiet:
            name = os.path.basename(result.get("input", f"model {result.get('id')}"))
            print(f"[{done}/{total}] {name}", file=sys.stderr, flush=True)
    return report


def _where(args):
    if args.scheduler:
        return f"on {args.scheduler}"
    jobs = max(1, args.jobs or os.cpu_count() or 1)
    return "in 1 process" if jobs == 1 else f"in {jobs} processes"


def _checked_model(args):
    """The absolute path of the model the jobs use; a bad model file fails here, once, not in
    every job."""
    from .model import DEFAULT_MODEL_PATH, load_model

    model = os.path.abspath(args.model) if args.model else DEFAULT_MODEL_PATH
    load_model(model)
    return model


def _cmd_segment(args):
    model = _checked_model(args)
    options = level_options(args)
    paths = mesh_files(args.folder)
    out = os.path.abspath(args.output)
    os.makedirs(out, exist_ok=True)
    timer = Stopwatch()
    rows = run_jobs(segment_job, [(os.path.abspath(p), out, model, options) for p in paths],
                    args.jobs, args.scheduler, _reporter(args.quiet))
    for r in rows:
        print(f"{r['input']}: {r['segments']} segments, {r['seconds']:.2f} s")
    print(f"{len(rows)} meshes {_where(args)} in {timer.seconds():.1f} s; "
          f"segmentations in {out}")
    return 0


def _cmd_skeleton(args):
    model = _checked_model(args)
    pairs = sequences(args.folder)
    out = os.path.abspath(args.output)
    os.makedirs(out, exist_ok=True)
    timer = Stopwatch()
    rows = run_jobs(skeleton_job, [(os.path.abspath(m), os.path.abspath(c), out, model, args.step)
                                   for m, c in pairs], args.jobs, args.scheduler,
                    _reporter(args.quiet))
    for r in rows:
        flag = "" if r["articulated"] else " (NOT articulated)"
        print(f"{r['input']}: {r['frames']} frames, {r['segments']} segments, "
              f"rig error {r['error_percent']:.2f}%{flag}, {r['seconds']:.2f} s")
    print(f"{len(rows)} sequences {_where(args)} in {timer.seconds():.1f} s; "
          f"skeletons in {out}")
    return 0


def _cmd_evaluate(args):
    import numpy as np

    from .evaluation import format_table, read_categories
    from .learning import parse_ids, princeton_models

    model = _checked_model(args)
    models = princeton_models(args.data, parse_ids(args.ids) if args.ids else None)
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    options = level_options(args)
    cache = os.path.abspath(args.cache) if args.cache else None
    timer = Stopwatch()
    tasks = [((m.model_id, os.path.abspath(m.mesh_path), [os.path.abspath(p) for p in m.seg_paths],
               model, out, cache, None, options),) for m in models]
    rows = run_jobs(evaluate_job, tasks, args.jobs, args.scheduler, _reporter(args.quiet))
    # As evaluation.evaluate: the NPRI baseline is the mean PRI of the random segmentations.
    expected_pri = float(np.mean([r["random_pri"] for r in rows]))
    categories = read_categories(args.data)
    for r in rows:
        r["scores"]["npri"] = (r["scores"]["pri"] - expected_pri) / (1.0 - expected_pri)
        r["category"] = categories.get(r["id"], "all")
    print(format_table(rows, {"expected_pri": expected_pri}))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1, default=float)
    print(f"{len(rows)} models {_where(args)} in {timer.seconds():.1f} s; "
          f"segmentations in {out}")
    return 0


def _cmd_train(args):
    from .learning import parse_ids, princeton_models, train
    from .model import save_model

    models = princeton_models(args.data, parse_ids(args.ids) if args.ids else None)
    cache = os.path.abspath(args.cache) if args.cache else None
    timer = Stopwatch()
    rows = run_jobs(features_job, [(os.path.abspath(m.mesh_path), cache, {}) for m in models],
                    args.jobs, args.scheduler, _reporter(args.quiet))
    fresh = sum(not r["from_cache"] for r in rows)
    print(f"features of {len(rows)} meshes ({fresh} computed, {len(rows) - fresh} from the cache) "
          f"{_where(args)} in {timer.seconds():.1f} s")
    if args.output:
        # Boosting reads the features from the cache just filled; it is one process.
        model = train(args.data, ids=[m.model_id for m in models], rounds=args.rounds,
                      cache_dir=cache, progress=False)
        save_model(model, args.output)
        print(f"trained {model.rounds} stumps; wrote {args.output}")
    return 0


def add_batch_parser(subparsers):
    """Register `batch` and its sub-commands on the main parser's subparsers."""
    batch = subparsers.add_parser(
        "batch", help="batch work over a folder on every core, or on a Dask cluster",
        description="One job per file, on every core (a process pool) or, with --scheduler, on "
                    "a Dask distributed cluster; the results are identical either way.")
    kinds = batch.add_subparsers(dest="batch_command", required=True)

    def common(p):
        p.add_argument("--jobs", type=int, help="local worker processes (default: one per core)")
        p.add_argument("--scheduler", help="Dask distributed scheduler address, e.g. "
                                           "tcp://host:8786 (default: local processes)")
        p.add_argument("--quiet", action="store_true", help="no line per finished job")

    p = kinds.add_parser("segment", help="segment every mesh file of a folder")
    p.add_argument("folder", help="folder of OFF, OBJ or PLY files")
    p.add_argument("--model", help="model file (default: the shipped model)")
    add_level_arguments(p)
    p.add_argument("-o", "--output", required=True, help="folder for the NAME.seg files")
    common(p)
    p.set_defaults(run=_cmd_segment)

    p = kinds.add_parser("skeleton", help="skeleton and rig of every animated mesh of a folder")
    p.add_argument("folder", help="folder of NAME.obj + NAME.pc2 (or .mdd) pairs, or of "
                                  "subfolders holding one each")
    p.add_argument("--model", help="model file (default: the shipped model)")
    p.add_argument("--step", type=int, default=1, help="boundary function on every n-th frame")
    p.add_argument("-o", "--output", required=True, help="folder for NAME.json and NAME.npz")
    common(p)
    p.set_defaults(run=_cmd_skeleton)

    p = kinds.add_parser("evaluate", help="segment and score a Princeton-layout folder")
    add_evaluate_arguments(p)
    p.add_argument("--json", help="also write the per-model rows to this JSON file")
    common(p)
    p.set_defaults(run=_cmd_evaluate)

    p = kinds.add_parser("train", help="training features of a Princeton-layout folder, then "
                                       "(with -o) the boosting")
    p.add_argument("--data", required=True, help="Princeton-layout folder (off/, seg/Benchmark/)")
    p.add_argument("--ids", help="model ids, e.g. 1-6,21-26 (default: all)")
    p.add_argument("--cache", help="feature cache folder (default: ~/.cache/meshseg/features)")
    p.add_argument("--rounds", type=int, help="boosting rounds T (default: the C++ default)")
    p.add_argument("-o", "--output", help="model file to write (default: features only)")
    common(p)
    p.set_defaults(run=_cmd_train)
    return batch
