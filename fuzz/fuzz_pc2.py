"""atheris target: read_pc2 (PC2 point caches)."""
import numpy as np

import pyfuzz

with pyfuzz.instrumented():
    from meshseg.animation_io import read_pc2


def check(data):
    frames, info = read_pc2(pyfuzz.scratch("input.pc2", data))
    assert frames.ndim == 3 and frames.shape[2] == 3 and np.isfinite(frames).all()
    assert set(info) == {"start_frame", "sample_rate"}


if __name__ == "__main__":
    pyfuzz.main(check)
