"""atheris target: read_mdd (MDD point caches)."""
import numpy as np

import pyfuzz

with pyfuzz.instrumented():
    from meshseg.animation_io import read_mdd


def check(data):
    frames, info = read_mdd(pyfuzz.scratch("input.mdd", data))
    assert frames.ndim == 3 and frames.shape[2] == 3 and np.isfinite(frames).all()
    assert info["times"].shape == (len(frames),)


if __name__ == "__main__":
    pyfuzz.main(check)
