"""Esc at every progress step of Segment and of Extract Skeleton leaves the scene exactly as it
was. The modal operator's own code runs (ModalWorkerMixin.modal, the Worker thread): the worker
is held at its k-th progress report, the panel shows that step, Esc arrives, the worker is let
go; for every k, and once more after the worker finished but before the timer saw it. (Reading
the mesh runs in invoke() and writing on the timer event that sees the worker done: no event
reaches the operator during either, so Esc cannot fall there.) Esc inside a native stage
(the features of a 40k-vertex mesh) stops it within a second, with the panel's progress moved on
within the stage."""

import threading
import time
import types

import bpy
import pytest

from addon_helpers import addon_names, full_snapshot, make_active, open_sample

pytestmark = pytest.mark.usefixtures("meshseg_addon")


class ModalRun:
    """What the operator instance holds between invoke() and the end of modal(), for a stand-in
    of the operator (an Operator cannot be made outside bpy.ops): the mixin's methods are
    called on it as they are on the operator."""

    def __init__(self, context, job, compute, what):
        ModalWorkerMixin, Worker = addon_names("meshseg.blender.worker", "ModalWorkerMixin", "Worker")

        self.mixin = ModalWorkerMixin
        self.what = what
        self.reports = []
        self.finished = []
        self._worker = Worker(job, compute, "test")
        self._area = None
        self._timer = context.window_manager.event_timer_add(0.1, window=context.window)
        context.window_manager.progress_begin(0, 100)

    def report(self, kind, message):
        self.reports.append((set(kind), message))

    def finish_worker(self, context, job, result):
        self.finished.append(result)
        return {'FINISHED'}

    def modal(self, context, event_type):
        event = types.SimpleNamespace(type=event_type, value='PRESS')
        return self.mixin.modal(self, context, event)

    def __getattr__(self, name):  # _show_status, _end_modal, show_segment_colors
        return getattr(self.mixin, name).__get__(self)


def count_reports(job, compute):
    calls = []
    compute(job, lambda fraction, message, *span: calls.append(message))
    return len(calls)


def cancel_at(context, job, compute, what, k, stages):
    """Run compute in the worker; hold it at its k-th report of `stages` (k past the last: let
    it finish), press Esc, let it go. Returns the ModalRun."""
    Cancelled = addon_names("meshseg.errors", "Cancelled")

    run = ModalRun(context, job, compute, what)
    worker = run._worker
    reached, release = threading.Event(), threading.Event()
    original, calls = worker.report, []

    def report(fraction, message, *span):
        original(fraction, message, *span)  # the step as the panel shows it (raises once cancelled)
        calls.append(message)
        if len(calls) == k:
            reached.set()
            release.wait(60)

    worker.report = report
    worker.thread.start()
    while worker.thread.is_alive() and not reached.wait(0.05):
        pass
    if not reached.is_set():  # k past the last report: the worker finished first
        assert worker.error is None and worker.result is not None
    else:
        assert run.modal(context, 'TIMER') == {'RUNNING_MODAL'}
        progress = context.window_manager.meshseg_progress
        assert progress.running and progress.message == calls[-1] and progress.title == what
    assert run.modal(context, 'ESC') == {'CANCELLED'}
    release.set()
    worker.thread.join(60)
    assert not worker.thread.is_alive()
    if len(calls) > k:
        raise AssertionError(f"the worker went on after Esc at step {k}: {calls[k:]}")
    if k < stages:  # the next report stops it; after the last one its result is dropped
        assert isinstance(worker.error, Cancelled), (k, calls[-1], worker.error)
    assert run.finished == []
    assert run.reports == [({'WARNING'}, f"{what} cancelled; nothing was changed")]
    assert not context.window_manager.meshseg_progress.running
    return run


def walk(context, prepare, compute, what):
    before = full_snapshot()
    job = prepare()
    assert full_snapshot() == before  # prepare reads only (frames are visited and restored)
    stages = count_reports(job, compute)
    assert stages >= 3, stages
    for k in range(1, stages + 2):
        cancel_at(context, job, compute, what, k, stages)
        assert full_snapshot() == before, f"{what}: Esc at step {k} of {stages} changed the scene"
    return stages


def user_state(obj):
    """Things a user has that a run must not touch: a vertex group, a seam, a selection."""
    group = obj.vertex_groups.new(name="user_group")
    group.add(list(range(0, len(obj.data.vertices), 5)), 0.5, 'REPLACE')
    obj.data.edges[0].use_seam = True


def test_esc_at_every_step_of_segment():
    operators = addon_names("meshseg.blender", "operators")

    context = bpy.context
    obj = open_sample("waving_arm", frame=7)
    user_state(obj)
    assert bpy.ops.meshseg.segment(mark_seams=True) == {'FINISHED'}  # an earlier result stays
    settings = context.scene.meshseg
    settings.mark_seams = True
    stages = walk(context, lambda: operators.prepare_segment(context, obj, settings),
                  operators._compute_segment_with_progress, "Segmentation")
    print(f"Segment: Esc at each of {stages} steps")


def test_esc_at_every_step_of_extract_skeleton():
    operators, rig = addon_names("meshseg.blender", "operators", "rig")

    context = bpy.context
    obj = open_sample("waving_arm")
    user_state(obj)
    settings = context.scene.meshseg
    settings.use_scene_range, settings.frame_start, settings.frame_end, settings.step = False, 1, 13, 4
    assert bpy.ops.meshseg.extract_skeleton(use_scene_range=False, frame_start=1, frame_end=13,
                                            step=4) == {'FINISHED'}  # an earlier rig stays
    obj.hide_set(False)
    make_active(obj)
    context.scene.frame_set(5)
    stages = walk(context, lambda: operators.prepare_skeleton(context, rig.rig_source(obj), settings),
                  operators.compute_skeleton, "Skeleton extraction")
    print(f"Extract Skeleton: Esc at each of {stages} steps")


def test_esc_inside_the_native_features_stops_within_a_second():
    """The worker in the features of a 40,962-vertex sphere: the panel's fraction moves within
    the stage (the native Progress is polled), Esc stops the native work within a second, and
    the scene is as it was."""
    operators = addon_names("meshseg.blender", "operators")
    Cancelled = addon_names("meshseg.errors", "Cancelled")

    context = bpy.context
    # 40,962 vertices; no UV map (a FLOAT2 attribute in 4.x, which full_snapshot does not read)
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=7, radius=1.0, calc_uvs=False)
    obj = context.active_object
    assert len(obj.data.vertices) == 40962
    before = full_snapshot()
    job = operators.prepare_segment(context, obj, context.scene.meshseg)
    run = ModalRun(context, job, operators._compute_segment_with_progress, "Segmentation")
    worker = run._worker
    worker.thread.start()
    panel = context.window_manager.meshseg_progress
    fractions = []
    deadline = time.monotonic() + 120
    while worker.thread.is_alive() and time.monotonic() < deadline:
        stage, inner = worker.progress.state()
        if stage == "shape_diameter" and inner > 0.0:
            break
        if stage:
            assert run.modal(context, 'TIMER') == {'RUNNING_MODAL'}
            fractions.append(panel.fraction)
        time.sleep(0.005)
    assert worker.thread.is_alive(), "the features ended before Esc"
    assert run.modal(context, 'TIMER') == {'RUNNING_MODAL'}
    fractions.append(panel.fraction)
    assert fractions == sorted(fractions) and fractions[-1] > fractions[0], fractions
    assert panel.message.endswith(": shape_diameter"), panel.message
    start = time.monotonic()
    assert run.modal(context, 'ESC') == {'CANCELLED'}
    worker.thread.join(30)
    seconds = time.monotonic() - start
    assert not worker.thread.is_alive()
    assert isinstance(worker.error, Cancelled), worker.error
    assert seconds < 1.0, seconds
    assert run.finished == []
    assert run.reports == [({'WARNING'}, "Segmentation cancelled; nothing was changed")]
    assert full_snapshot() == before
    bpy.data.objects.remove(obj)
    print(f"Segment: Esc inside shape_diameter stopped in {seconds:.3f} s")
