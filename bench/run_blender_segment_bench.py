"""Segment Mesh (the add-on's operator, execute path) on 284.off subdivided to FACTOR x its faces
(1, 4, 16 = 407,874 vertices, 64) in headless Blender: wall and CPU seconds of reading the mesh,
computing (features, H, segment()), writing, and when each progress stage began.

Usage: blender -b --factory-startup --python bench/run_blender_segment_bench.py -- [FACTOR]
A benchmark, not a test."""
import os, sys, time
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon")); sys.path.insert(0, os.path.join(ROOT, "bench"))
import bpy, addon_utils
from run_scaling_bench import read_off, subdivide
factor = int(sys.argv[sys.argv.index("--") + 1]) if "--" in sys.argv else 16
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
from meshseg.blender import operators, mesh_io
times, results = {}, {}
def timed(name, fn):
    def wrapper(*a, **k):
        t0 = time.perf_counter(); c0 = time.process_time()
        try:
            results[name] = fn(*a, **k)
            return results[name]
        finally:
            times[name] = (time.perf_counter() - t0, time.process_time() - c0)
    return wrapper
operators.prepare_segment = timed("read", operators.prepare_segment)
operators.compute_segment = timed("compute", operators.compute_segment)
operators.apply_segment = timed("write", operators.apply_segment)
stage_times = []
orig_stage = operators.StageProgress.stage
def stage(self, name):
    stage_times.append((time.perf_counter(), name)); return orig_stage(self, name)
operators.StageProgress.stage = stage
t = time.perf_counter(); c = time.process_time()
r = bpy.ops.meshseg.segment()
total = time.perf_counter() - t
print(f"BENCH operator {r} total {total:.2f} s cpu {time.process_time() - c:.2f} s load {os.getloadavg()[0]:.1f}", flush=True)
for k, (w, cp) in times.items():
    print(f"BENCH {k} wall {w:.2f} cpu {cp:.2f}")
prev = t
for ts, name in stage_times:
    print(f"BENCH progress '{name}' at {ts - t:.2f} s (+{ts - prev:.2f})"); prev = ts
if "compute" in results:
    print("BENCH stage seconds " + ", ".join(f"{k} {v:.2f}" for k, v in results["compute"].seconds.items()))
print(f"BENCH segments {obj.meshseg_result.num_segments} seconds {obj.meshseg_result.seconds:.2f}")
