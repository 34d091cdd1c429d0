"""A worker thread for the interactive UI, shared by the long operators (Segment, Extract
Skeleton).

Every long operator is split into prepare (main thread, reads bpy) -> compute (no bpy) ->
apply (main thread, writes). execute() runs the three in a row (that is what `blender -b` and
scripts get); invoke() in the interactive UI runs compute in a thread via ModalWorkerMixin,
polls it from a timer, shows progress (status bar, cursor, and the panel through
WindowManager.meshseg_progress) and cancels on Esc. Nothing is written before apply, so a
cancel or a failure leaves the scene as it was.
"""

import threading

import bpy

from ..polygons import Cancelled
from .reporting import report_failure


class Worker:
    """State shared with the worker thread: plain Python only (no bpy structs off the main
    thread, so not the operator itself). compute(job, report) calls report(fraction, message),
    which raises Cancelled once cancel is set."""

    def __init__(self, job, compute, name):
        self.job = job
        self.compute = compute
        self.fraction = 0.0
        self.message = "starting"
        self.cancel = threading.Event()
        self.result = None
        self.error = None
        self.thread = threading.Thread(target=self.run, name=f"meshseg {name}", daemon=True)

    def report(self, fraction, message):
        if self.cancel.is_set():
            raise Cancelled()
        self.fraction, self.message = float(fraction), message

    def run(self):
        try:
            self.result = self.compute(self.job, self.report)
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
        worker = self._worker
        context.window_manager.progress_update(int(100 * worker.fraction))
        context.workspace.status_text_set(
            f"meshseg: {worker.message} ({100 * worker.fraction:.0f}%) ... Esc to cancel")
        _set_panel_progress(context, True, worker.fraction, worker.message, self.what)

    def _end_modal(self, context):
        window_manager = context.window_manager
        window_manager.event_timer_remove(self._timer)
        window_manager.progress_end()
        context.workspace.status_text_set(None)
        _set_panel_progress(context, False, 0.0, "", "")

    def modal(self, context, event):
        worker = self._worker
        if event.type == 'ESC' and event.value == 'PRESS':
            # The running native stage finishes in the background; its result is dropped.
            worker.cancel.set()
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
