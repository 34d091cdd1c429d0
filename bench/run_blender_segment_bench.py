"""Segment Mesh (the add-on's operator) on 284.off subdivided to FACTOR x its faces (1, 4, 16 =
407,874 vertices, 64) in headless Blender. Three parts (--parts, default all):

  execute  bpy.ops.meshseg.segment() (the execute path): wall and CPU seconds of reading the mesh
           (prepare_segment), computing (features, H, segment()), writing (apply_segment), and
           when each progress stage began.
  modal    the interactive path's worker (blender/worker.py: the Worker thread running
           _compute_segment_with_progress, polled as the modal timer polls it, every 0.1 s):
           the longest time the shown fraction did not move, and the fractions over time.
  cancel   the same worker, Esc (Worker.stop, what modal() does on Esc) once the native work is
           in each of the stages global_curvature, shape_diameter and segmentation (30% of its
           units): seconds from Esc until the worker thread ended, and that it raised Cancelled.

Usage: blender -b --factory-startup --python bench/run_blender_segment_bench.py -- [FACTOR]
       [--parts execute,modal,cancel]
A benchmark, not a test: one run each."""
import os, sys, time
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon")); sys.path.insert(0, os.path.join(ROOT, "bench"))
import bpy, addon_utils
from run_scaling_bench import read_off, subdivide

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
parts = {"execute", "modal", "cancel"}
if "--parts" in args:
    parts = set(args[args.index("--parts") + 1].split(","))
    del args[args.index("--parts"):args.index("--parts") + 2]
factor = int(args[0]) if args else 16
V, F = read_off(os.path.join(os.path.dirname(ROOT), "shared", "data", "princeton-seg", "off", "284.off"))
f = 1
while f < factor:
    V, F = subdivide(V, F); f *= 4
t = time.perf_counter()
mesh = bpy.data.meshes.new("arm"); mesh.from_pydata(V.tolist(), [], F.tolist()); mesh.update()
obj = bpy.data.objects.new("arm", mesh); bpy.context.scene.collection.objects.link(obj)
bpy.context.view_layer.objects.active = obj; obj.select_set(True)
print(f"BENCH made mesh {len(V)} vertices in {time.perf_counter() - t:.2f} s", flush=True)
assert addon_utils.enable("meshseg", default_set=True) is not None
from meshseg.blender import operators, worker as worker_module
from meshseg.errors import Cancelled


def cpu():
    """Process CPU seconds, every thread (TBB's included)."""
    return time.process_time()


def run_execute():
    times, results = {}, {}

    def timed(name, fn):
        def wrapper(*a, **k):
            t0 = time.perf_counter(); c0 = cpu()
            try:
                results[name] = fn(*a, **k)
                return results[name]
            finally:
                times[name] = (time.perf_counter() - t0, cpu() - c0)
        return wrapper

    originals = operators.prepare_segment, operators.compute_segment, operators.apply_segment
    operators.prepare_segment = timed("read", operators.prepare_segment)
    operators.compute_segment = timed("compute", operators.compute_segment)
    operators.apply_segment = timed("write", operators.apply_segment)
    stage_times = []
    orig_stage = operators.StageProgress.stage

    def stage(self, name):
        stage_times.append((time.perf_counter(), name)); return orig_stage(self, name)

    operators.StageProgress.stage = stage
    t = time.perf_counter(); c = cpu()
    r = bpy.ops.meshseg.segment()
    total = time.perf_counter() - t
    operators.StageProgress.stage = orig_stage
    operators.prepare_segment, operators.compute_segment, operators.apply_segment = originals
    print(f"BENCH execute {r} total {total:.2f} s cpu {cpu() - c:.2f} s load {os.getloadavg()[0]:.1f}", flush=True)
    for k, (w, cp) in times.items():
        print(f"BENCH execute {k} wall {w:.2f} cpu {cp:.2f}")
    prev = t
    for ts, name in stage_times:
        print(f"BENCH execute progress '{name}' at {ts - t:.2f} s (+{ts - prev:.2f})"); prev = ts
    if "compute" in results:
        print("BENCH execute stage seconds " + ", ".join(f"{k} {v:.2f}" for k, v in results["compute"].seconds.items()))
    print(f"BENCH execute segments {obj.meshseg_result.num_segments}", flush=True)


def start_worker():
    job = operators.prepare_segment(bpy.context, obj, bpy.context.scene.meshseg)
    worker = worker_module.Worker(job, operators._compute_segment_with_progress, "bench")
    worker.thread.start()
    return worker


def run_modal():
    t = time.perf_counter(); c = cpu()
    worker = start_worker()
    samples, last_change, longest, last = [], time.perf_counter(), (0.0, ""), None
    while worker.thread.is_alive():
        now = time.perf_counter()
        fraction, message = worker.live()
        if last is None or fraction != last[0]:
            if now - last_change > longest[0]:
                longest = (now - last_change, last[1] if last else "")
            last_change, last = now, (fraction, message)
            samples.append((now - t, fraction, message))
        time.sleep(0.1)
    worker.thread.join()
    assert worker.error is None, worker.error
    print(f"BENCH modal compute {time.perf_counter() - t:.2f} s cpu {cpu() - c:.2f} s load "
          f"{os.getloadavg()[0]:.1f}; {len(samples)} distinct fractions; longest without a "
          f"move {longest[0]:.2f} s (in '{longest[1]}')", flush=True)
    shown = -1.0
    for ts, fraction, message in samples:
        if fraction - shown >= 0.05 or ts == samples[-1][0]:
            print(f"BENCH modal {ts:7.2f} s {100 * fraction:5.1f}% {message}")
            shown = fraction


def run_cancel(stage, at):
    t = time.perf_counter()
    worker = start_worker()
    while worker.thread.is_alive():
        name, inner = worker.progress.state()
        if name == stage and inner >= at:
            break
        time.sleep(0.01)
    if not worker.thread.is_alive():
        print(f"BENCH cancel in {stage}: the work ended first")
        return
    start = time.perf_counter()
    worker.stop()
    worker.thread.join()
    latency = time.perf_counter() - start
    print(f"BENCH cancel in {stage} at {100 * at:.0f}% (after {start - t:.1f} s): stopped in "
          f"{latency:.3f} s, {type(worker.error).__name__}, load {os.getloadavg()[0]:.1f}", flush=True)
    assert isinstance(worker.error, Cancelled), worker.error


if "execute" in parts:
    run_execute()
if "modal" in parts:
    run_modal()
if "cancel" in parts:
    for stage, at in (("global_curvature", 0.3), ("shape_diameter", 0.3), ("segmentation", 0.3)):
        run_cancel(stage, at)
