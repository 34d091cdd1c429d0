"""Progress and cancellation of the native work (native/include/meshseg/progress.h): a
Progress passed to edge_features() / segment() reports its stages with fractions that only
grow, and cancel() from another thread stops the running native stage within a second with
errors.Cancelled, leaving nothing behind (the next call gives what it gave before)."""

import threading
import time

import numpy as np
import pytest

from meshseg import _native
from meshseg.errors import Cancelled, MeshsegError
from meshseg.segmentation import Progress, Segmenter, segment
from shapes import icosphere, waisted_tube


@pytest.fixture(scope="module")
def big_sphere():
    """40,962 vertices: features and segment() each take a second or more here."""
    return icosphere(subdivisions=6)


def band_H(V, F, bands=9):
    """+1 on the edges near `bands` horizontal circles of the sphere, -1 elsewhere."""
    E = _native.mesh_edges(V, F)
    z = 0.5 * (V[E[:, 0], 2] + V[E[:, 1], 2])
    centres = np.linspace(-0.8, 0.8, bands)
    return np.where(np.min(np.abs(z[:, None] - centres[None, :]), axis=1) < 0.02, 1.0, -1.0)


class Run:
    """fn(progress) in a thread; the states seen while it runs, polled every millisecond."""

    def __init__(self, fn):
        self.progress = Progress()
        self.states, self.result, self.error = [], None, None
        self.thread = threading.Thread(target=self._run, args=(fn,), daemon=True)
        self.thread.start()

    def _run(self, fn):
        try:
            self.result = fn(self.progress)
        except BaseException as error:
            self.error = error

    def wait_for(self, stages, timeout=120.0):
        """Poll until the work is inside one of `stages` (fraction > 0); False if it ended first."""
        end = time.monotonic() + timeout
        while self.thread.is_alive() and time.monotonic() < end:
            stage, fraction = self.progress.state()
            self.states.append((stage, fraction))
            if stage in stages and fraction > 0.0:
                return True
            time.sleep(0.001)
        return False

    def cancel(self):
        """Cancel and wait: the seconds until the call returned."""
        start = time.monotonic()
        self.progress.cancel()
        self.thread.join(30)
        assert not self.thread.is_alive()
        return time.monotonic() - start


def test_cancelled_is_the_package_error_and_a_cancelled_progress_stops_at_once():
    assert issubclass(Cancelled, MeshsegError)
    V, F, _ = waisted_tube(segments=24, stations=49)
    progress = Progress()
    assert progress.state() == ("", 0.0) and not progress.cancelled
    progress.cancel()
    assert progress.cancelled
    with pytest.raises(Cancelled):
        segment(V, F, progress=progress)
    with pytest.raises(Cancelled):
        Segmenter(V, F, H=np.zeros(len(_native.mesh_edges(V, F)))).segment(progress=progress)
    with pytest.raises(ValueError):  # bad input is still bad input
        Segmenter(V, F, H=np.zeros(len(_native.mesh_edges(V, F)))).segment(progress=progress,
                                                                           levels=0)


def test_fractions_grow_and_the_result_is_the_same():
    V, F, _ = waisted_tube(segments=48, stations=193)
    run = Run(lambda progress: segment(V, F, progress=progress))
    run.wait_for(())  # poll until it ends
    run.thread.join()
    assert run.error is None
    seen = [stage for stage, _ in run.states]
    for stage in set(seen) - {""}:
        fractions = [f for s, f in run.states if s == stage]
        assert fractions == sorted(fractions), stage
    assert run.progress.state() == ("segmentation", 1.0)
    plain = segment(V, F)
    assert np.array_equal(run.result.face_labels, plain.face_labels)
    assert run.result.num_segments == plain.num_segments >= 2


def test_cancel_during_the_features_returns_within_a_second(big_sphere):
    V, F = big_sphere
    run = Run(lambda progress: Segmenter(V, F, progress=progress))
    assert run.wait_for({"global_curvature", "shape_diameter"}), run.states[-1:]
    seconds = run.cancel()
    assert isinstance(run.error, Cancelled), run.error
    assert seconds < 1.0, seconds
    assert run.progress.state()[1] < 1.0


def test_cancel_during_segment_returns_within_a_second_and_leaves_nothing(big_sphere):
    V, F = big_sphere
    H = band_H(V, F)
    segmenter = Segmenter(V, F, H=H)
    before = segmenter.segment()
    run = Run(lambda progress: segmenter.segment(progress=progress))
    assert run.wait_for({"segmentation"}), "segment() ended before the cancel"
    at_cancel = run.progress.state()
    seconds = run.cancel()
    assert isinstance(run.error, Cancelled), run.error
    assert seconds < 1.0, seconds
    assert run.progress.state()[1] < 1.0, (at_cancel, run.progress.state())
    after = segmenter.segment()
    assert np.array_equal(after.face_labels, before.face_labels)
    assert after.num_segments == before.num_segments
