"""Timing and a terminal progress bar for long command-line work (stderr; plain lines when not
a tty). Stopwatch is the one timer of the Python side: use it rather than time.perf_counter."""

import sys
import time
from contextlib import contextmanager


class Stopwatch:
    """timer = Stopwatch(); ...; timer.seconds() -> wall seconds since it was made (or restarted)."""

    def __init__(self):
        self.start = time.perf_counter()

    def seconds(self):
        return time.perf_counter() - self.start

    def restart(self):
        """The seconds so far; the count starts again from now."""
        now = time.perf_counter()
        elapsed, self.start = now - self.start, now
        return elapsed


@contextmanager
def timed(seconds, name):
    """with timed(seconds, "features"): ... adds the block's wall seconds to seconds[name] (a
    dict; the entry is created at 0), also when the block raises."""
    timer = Stopwatch()
    try:
        yield timer
    finally:
        seconds[name] = seconds.get(name, 0.0) + timer.seconds()


class ProgressBar:
    """Usage: with ProgressBar(total, "features") as bar: ... bar.advance(label)."""

    def __init__(self, total, title, stream=None, width=30):
        self.total = max(int(total), 1)
        self.title = title
        self.stream = stream or sys.stderr
        self.width = width
        self.done = 0
        self.timer = Stopwatch()
        self.interactive = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._last_line = 0.0

    def __enter__(self):
        self._draw("")
        return self

    def advance(self, label="", steps=1):
        self.done = min(self.total, self.done + steps)
        self._draw(label)

    def _draw(self, label):
        elapsed = self.timer.seconds()
        fraction = self.done / self.total
        if self.interactive:
            filled = int(self.width * fraction)
            eta = elapsed / fraction - elapsed if fraction > 0 else 0.0
            text = (f"\r{self.title} [{'#' * filled}{'.' * (self.width - filled)}] "
                    f"{self.done}/{self.total} {elapsed:5.1f}s eta {eta:5.1f}s {label[:30]:<30}")
            self.stream.write(text)
            self.stream.flush()
        elif self.done == self.total or elapsed - self._last_line >= 5.0:
            # Headless logs get a line every few seconds instead of a redrawn bar.
            self._last_line = elapsed
            self.stream.write(f"{self.title}: {self.done}/{self.total} ({elapsed:.1f}s) {label}\n")
            self.stream.flush()

    def __exit__(self, *exc):
        if self.interactive:
            self.stream.write("\n")
            self.stream.flush()
        return False
