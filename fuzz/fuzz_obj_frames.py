"""atheris target: read_frames on a folder of OBJ frames (the bytes, split at NUL bytes, are
up to four frame files)."""
import os

import numpy as np

import pyfuzz

with pyfuzz.instrumented():
    from meshseg.animation_io import read_frames


def check(data):
    folder = pyfuzz.scratch("frames")
    for k, part in enumerate(data.split(b"\0")[:4]):
        with open(os.path.join(folder, f"frame{k + 1}.obj"), "wb") as f:
            f.write(part)
    F, frames = read_frames(folder)
    assert frames.ndim == 3 and frames.shape[2] == 3 and np.isfinite(frames).all()
    assert F.ndim == 2 and F.shape[1] == 3 and (F >= 0).all() and (F < frames.shape[1]).all()


if __name__ == "__main__":
    pyfuzz.main(check)
