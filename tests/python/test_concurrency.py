"""Concurrency (issue 18): segment() and the skeleton pipeline called from several Python
threads at once, on different meshes, give what they give one at a time. The native calls
release the GIL (native/python/bind_*.cpp), so the threads really overlap in the C++ (Embree,
TBB, the stages); scripts/test_sanitize.sh --thread runs this file under ThreadSanitizer."""

import glob
import os
import threading

import numpy as np
import pytest

from meshseg import _native
from meshseg.animation import extract_skeleton
from meshseg.segmentation import segment
from shapes import grid_box, icosphere, waisted_tube
from test_animation import bending_tube, ring_H, two_joint_arm

@pytest.fixture(scope="module", autouse=True)
def native_threads():
    """MESHSEG_TEST_MAX_THREADS=n limits TBB to n threads here. scripts/test_sanitize.sh --thread
    sets 1: libtbb is not built with TSan, so its task hand-overs between its own threads look
    like races; with one TBB thread the threads that meet in the native code are ours."""
    threads = int(os.environ.get("MESHSEG_TEST_MAX_THREADS", "0"))
    if threads:
        _native.set_max_threads(threads)
    yield
    if threads:
        _native.set_max_threads(0)


def segmentation_jobs():
    """Different small meshes, each through the whole segment() (features, H, stages)."""
    tube, tube_F, _ = waisted_tube(segments=24, stations=49)
    short, short_F, _ = waisted_tube(length=3.0, waist=0.3, segments=20, stations=41)
    sphere, sphere_F = icosphere(subdivisions=2)
    box, box_F = grid_box((1.0, 0.6, 2.0), n=6)
    return [
        ("waisted tube", lambda: segment(tube, tube_F)),
        ("short tube, 1 level, no snake", lambda: segment(short, short_F, levels=1, use_snake=False)),
        ("icosphere", lambda: segment(sphere, sphere_F)),
        ("box", lambda: segment(box, box_F, threshold=-0.2)),
    ]


def skeleton_jobs():
    """Procedural animations: the whole extract_skeleton (per-frame H from the model included)
    and, on the two-joint arm, the pipeline from a given H."""
    _, bend_F, bend = bending_tube([0.0, 0.4, 0.8, 1.2])
    arm_V, arm_F, arm, _ = two_joint_arm([0.0, 0.3, 0.6, 0.9], [0.0, 0.5, 1.0, 1.5])
    arm_H = ring_H(arm_V, arm_F, [-0.5, 0.5])
    return [
        ("bending tube", lambda: extract_skeleton(bend_F, bend, frames_per_call=2)),
        ("two-joint arm, given H", lambda: extract_skeleton(arm_F, arm, H=arm_H)),
    ]


def shared_data_jobs(shared_data):
    """The smallest Princeton mesh and the cylinder rig of the shared data, when present."""
    from meshseg.animation_io import read_mesh_frames
    from meshseg.mesh import load_mesh

    jobs = []
    princeton = os.path.join(shared_data, "princeton-seg", "off", "125.off")
    if os.path.isfile(princeton):
        mesh = load_mesh(princeton)
        jobs.append(("princeton 125", lambda: segment(mesh.V, mesh.F)))
    directory = os.path.join(shared_data, "animations", "cylinder-gt-rig")
    rest = os.path.join(directory, "cylinder.obj")
    if os.path.isfile(rest):
        poses = sorted(glob.glob(os.path.join(directory, "poses-*", "*.obj")))[:6]
        F, frames = read_mesh_frames([rest] + poses, load_mesh(rest).F)
        jobs.append(("cylinder-gt-rig", lambda: extract_skeleton(F, frames)))
    if not jobs:
        pytest.skip("neither princeton-seg/off/125.off nor cylinder-gt-rig in the shared data")
    return jobs


def result_arrays(result):
    """Everything a result holds (the stage timings aside), as name -> value."""
    out = {}
    for name, value in vars(result).items():
        if name == "seconds":
            continue
        if isinstance(value, list) and value and isinstance(value[0], np.ndarray):
            value = [v.tolist() for v in value]
        out[name] = value
    return out


def assert_identical(name, got, expected):
    got, expected = result_arrays(got), result_arrays(expected)
    assert got.keys() == expected.keys(), name
    for key in expected:
        a, b = got[key], expected[key]
        if isinstance(b, np.ndarray):
            assert a.shape == b.shape and np.array_equal(a, b, equal_nan=True), f"{name}: {key}"
        else:
            assert a == b, f"{name}: {key}"


def run_concurrently(jobs):
    """Every job on its own thread, all released at once (a barrier); returns the results in
    job order, or raises the first job's exception."""
    results, errors = [None] * len(jobs), [None] * len(jobs)
    start = threading.Barrier(len(jobs))

    def work(i, job):
        start.wait()
        try:
            results[i] = job()
        except BaseException as e:  # noqa: B036 - re-raised in the main thread
            errors[i] = e

    workers = [threading.Thread(target=work, args=(i, job)) for i, (_, job) in enumerate(jobs)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    for e in errors:
        if e is not None:
            raise e
    return results


def check(jobs):
    expected = [job() for _, job in jobs]  # one at a time
    # Each job twice at once: different meshes side by side, and the same mesh in two threads.
    doubled = jobs + jobs
    got = run_concurrently(doubled)
    for (name, _), result, reference in zip(doubled, got, expected + expected):
        assert_identical(name, result, reference)


def test_the_bindings_release_the_gil():
    """A long native call lets another Python thread run meanwhile (else the threads below
    would take turns and prove nothing)."""
    V, F, _ = waisted_tube()
    ticks, done = [], threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(1)
            done.wait(0.001)

    ticker = threading.Thread(target=tick)
    ticker.start()
    try:
        before = len(ticks)
        _native.edge_features(V, F)
        during = len(ticks) - before
    finally:
        done.set()
        ticker.join()
    assert during > 3


def test_segment_from_several_threads():
    check(segmentation_jobs())


def test_skeleton_pipeline_from_several_threads():
    check(skeleton_jobs())


def test_segment_and_skeleton_side_by_side():
    check(segmentation_jobs()[:2] + skeleton_jobs()[:1])


def test_shared_data_from_several_threads(shared_data):
    check(shared_data_jobs(shared_data))
