"""The command-line preview renderer draws what it is given."""

import struct
import zlib

import numpy as np

from meshseg.preview import render, view_rotation, write_png
from shapes import grid_box


def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])
    idat, i = b"", 8
    while i < len(data):
        length, = struct.unpack(">I", data[i:i + 4])
        if data[i + 4:i + 8] == b"IDAT":
            idat += data[i + 8:i + 8 + length]
        i += 12 + length
    rows = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(height, 1 + 3 * width)
    return rows[:, 1:].reshape(height, width, 3)


def test_box_is_drawn_in_its_colours(tmp_path):
    V, F = grid_box(n=2)
    colors = np.tile([[200, 30, 30]], (len(F), 1)).astype(np.uint8)
    top = V[F].mean(axis=1)[:, 1] > 0.49
    colors[top] = [30, 30, 200]
    image = render(V, F, colors, size=120, rotation=view_rotation(30, 30),
                   polylines=[(np.array([[-0.5, 0.5, 0.5], [0.5, 0.5, 0.5]]), (0, 255, 0), 3)])
    write_png(tmp_path / "box.png", image)
    back = read_png(tmp_path / "box.png")
    np.testing.assert_array_equal(back, image)
    reddish = (back[:, :, 0] > 2 * back[:, :, 2]) & (back[:, :, 0] > 60)
    bluish = (back[:, :, 2] > 2 * back[:, :, 0]) & (back[:, :, 2] > 60)
    green = (back[:, :, 1] == 255) & (back[:, :, 0] == 0)
    assert reddish.sum() > 500 and bluish.sum() > 200 and green.sum() > 30
    # Seen from above, the blue top is above the red sides in the picture.
    assert np.mean(np.nonzero(bluish)[0]) < np.mean(np.nonzero(reddish)[0])
    assert np.all(back[0, 0] == 255)  # background
