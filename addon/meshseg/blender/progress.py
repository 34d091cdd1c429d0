"""Progress over named stages, safe in background mode.

The window manager's progress (the number on the cursor in the UI) is a no-op headless, so in
background mode each stage is also printed as one console line."""

import sys

import bpy

from ..progress import Stopwatch


class StageProgress:
    """with StageProgress(context, "segment", stages) as progress: progress.stage(name)..."""

    def __init__(self, context, title, stages):
        self.window_manager = context.window_manager
        self.title = title
        self.stages = list(stages)
        self.timer = Stopwatch()

    def __enter__(self):
        self.window_manager.progress_begin(0, len(self.stages))
        return self

    def stage(self, name):
        index = self.stages.index(name) if name in self.stages else len(self.stages)
        self.window_manager.progress_update(index)
        if bpy.app.background:
            print(f"meshseg {self.title}: {name} ({index + 1}/{len(self.stages)}, "
                  f"{self.timer.seconds():.1f} s)", file=sys.stdout, flush=True)

    def __exit__(self, *exc):
        self.window_manager.progress_end()
        return False
