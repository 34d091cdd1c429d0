"""A worker thread for the interactive UI, shared by the long operators (Segment, Extract
Skeleton).

Every long operator is split into prepare (main thread, reads bpy) -> compute (no bpy) ->
apply (main thread, writes). execute() runs the three in a row (that is what `blender -b` and
scripts get); invoke() in the interactive UI runs compute in a thread via ModalWorkerMixin,
polls it from a timer, shows progress (status bar, cursor, and the panel through
WindowManager.meshseg_progress) and cancels on Esc. Nothing is written before apply, so a
cancel or a failure leaves the scene as it was.

Inside a long native stage (features, segment()) the progress moves too: the worker's native
Progress is polled by the timer (the native code never calls back into Python), and Esc
cancels it, so the native stage stops within a fraction of a second instead of running on.
"""

import threading

import bpy

from ..errors import Cancelled
from ..segmentation import Progress
from .reporting import report_failure


class Worker:
    """State shared with the worker thread: plain Python only (no bpy structs off the main
    thread, so not the operator itself). compute(job, report, progress) calls
    report(fraction, message[, span, substages]), which raises Cancelled once cancel is set,
    and hands `progress` (a native Progress) to the native calls.

    span: the share of the whole that the step just reported takes; substages: {native stage:
    (start, end)} fractions of that step, so that live() can place the native progress inside it."""

    def __init__(self, job, compute, name):
        self.job = job
        self.compute = compute
        self.fraction = 0.0
        self.message = "starting"
        self.span, self.substages = 0.0, {}
        self.cancel = threading.Event()
        self.progress = Progress()
        self.result = None
        self.error = None
        self.thread = threading.Thread(target=self.run, name=f"meshseg {name}", daemon=True)

    def report(self, fraction, message, span=0.0, substages=None):
        if self.cancel.is_set():
            raise Cancelled("cancelled")
        self.fraction, self.message = float(fraction), message
        self.span, self.substages = float(span), dict(substages or {})

    def stop(self):
        """Esc: the next report, or the running native stage at its next check, raises Cancelled."""
        self.cancel.set()
        self.progress.cancel()

    def live(self):
        """(fraction, message) now: the last report, moved on by the native stage running."""
        fraction, message, span, substages = self.fraction, self.message, self.span, self.substages
        stage, inner = self.progress.state()
        if span > 0.0 and stage in substages:
            start, end = substages[stage]
            return fraction + span * (start + (end - start) * inner), f"{message}: {stage}"
        return fraction, message

    def run(self):
        try:
            self.result = self.compute(self.job, self.report, self.progress)
        except BaseException as error:  # reported on the main thread
            self.error = error


class ModalWorkerMixin:
    """For an Operator: self.start_worker(context, job, compute, name) from invoke();
    subclasses define `what` (a label for messages) and finish_worker(context, job, result) ->
    set (the apply step, on the main thread; its exceptions become report_failure reports)."""

    what = "Work"

    def start_worker(self, context, job, compute, name):
        self._worker = Worker(job, compute, name)
        self._area = context.area
        window_manager = context.window_manager
        self._timer = window_manager.event_timer_add(0.1, window=context.window)
        window_manager.modal_handler_add(self)
        window_manager.progress_begin(0, 100)
        self._worker.thread.start()
        self._show_status(context)
        return {'RUNNING_MODAL'}

    def show_segment_colors(self, context):
        """The segment colours in the 3D view the button was pressed in (UI only: there is no
        view in background mode, and other views are the user's business)."""
        area = self._area
        if area is not None and context.screen is not None and area in context.screen.areas[:]:
            show_segment_colors(area)

    def _show_status(self, context):
        fraction, message = self._worker.live()
        context.window_manager.progress_update(int(100 * fraction))
        context.workspace.status_text_set(
            f"meshseg: {message} ({100 * fraction:.0f}%) ... Esc to cancel")
        _set_panel_progress(context, True, fraction, message, self.what)

    def _end_modal(self, context):
        window_manager = context.window_manager
        window_manager.event_timer_remove(self._timer)
        window_manager.progress_end()
        context.workspace.status_text_set(None)
        _set_panel_progress(context, False, 0.0, "", "")

    def modal(self, context, event):
        worker = self._worker
        if event.type == 'ESC' and event.value == 'PRESS':
            # The running native stage stops at its next check (well within a second) and
            # raises Cancelled in the worker thread; nothing of it is kept.
            worker.stop()
            self._end_modal(context)
            return report_failure(self, Cancelled(), self.what)
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        if worker.thread.is_alive():
            self._show_status(context)
            return {'RUNNING_MODAL'}
        self._end_modal(context)
        if worker.error is not None:
            return report_failure(self, worker.error, self.what)
        try:
            return self.finish_worker(context, worker.job, worker.result)
        except Exception as error:
            return report_failure(self, error, self.what)


def _set_panel_progress(context, running, fraction, message, title):
    """What the panel's progress bar shows; the sidebars of the 3D views are redrawn (a timer
    event alone does not redraw them)."""
    progress = context.window_manager.meshseg_progress
    progress.running, progress.fraction = running, fraction
    progress.message, progress.title = message, title
    for window in context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == 'VIEW_3D':
                for region in area.regions:
                    if region.type == 'UI':
                        region.tag_redraw()


def show_segment_colors(area):
    """Solid shading of a 3D view by the active colour attribute: where Segment and the rigged
    copy keep the segment colours (the default, Material, draws them grey)."""
    if area.type != 'VIEW_3D':
        return
    shading = area.spaces.active.shading
    if shading.type == 'SOLID':
        shading.color_type = 'VERTEX'


def interactive(context):
    """True when invoke() may run a modal worker (never in background mode)."""
    return not bpy.app.background and context.window is not None
