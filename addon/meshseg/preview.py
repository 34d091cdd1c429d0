"""Pictures without Blender: a small orthographic z-buffer rasteriser (numpy) with flat shading,
per-face colours and optional polylines (boundaries, bones), written as PNG with zlib. For
looking at results from the command line and in tests; the add-on uses Blender's renderer."""

import struct
import zlib

import numpy as np


def write_png(path, rgb):
    """rgb: H by W by 3 uint8."""
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    height, width, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(height))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    with open(path, "wb") as out:
        out.write(b"\x89PNG\r\n\x1a\n")
        out.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)))
        out.write(chunk(b"IDAT", zlib.compress(raw, 6)))
        out.write(chunk(b"IEND", b""))


def view_rotation(azimuth_degrees=30.0, elevation_degrees=20.0, up_axis=1):
    """Rotation taking world coordinates to view coordinates (x right, y up, z towards the
    viewer) for a camera orbiting the up axis."""
    a, e = np.radians(azimuth_degrees), np.radians(elevation_degrees)
    # Put the up axis on y first.
    perm = {0: [1, 2, 0], 1: [0, 1, 2], 2: [0, 2, 1]}[up_axis]
    P = np.eye(3)[perm]
    if up_axis == 2:
        P[2] *= -1.0
    Ry = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    Rx = np.array([[1, 0, 0], [0, np.cos(e), -np.sin(e)], [0, np.sin(e), np.cos(e)]])
    return Rx @ Ry @ P


def render(V, F, face_colors, size=600, rotation=None, polylines=(), points=(), background=255):
    """Image (size by size by 3 uint8) of the mesh with flat-shaded face colours (#F by 3 uint8),
    polylines [(#P by 3 positions, rgb, width)] drawn on top, and points [(#Q by 3, rgb, radius)]."""
    R = view_rotation() if rotation is None else rotation
    Q = np.asarray(V, float) @ R.T
    lo, hi = Q.min(0), Q.max(0)
    scale = 0.9 * size / max(hi[0] - lo[0], hi[1] - lo[1], 1e-12)
    centre = 0.5 * (lo + hi)

    def to_screen(points3):
        p = (np.asarray(points3, float) @ R.T - centre) * scale
        return np.column_stack([p[:, 0] + size / 2, size / 2 - p[:, 1], p[:, 2]])

    S = to_screen(V)
    image = np.full((size, size, 3), background, dtype=np.uint8)
    depth = np.full((size, size), -np.inf)
    tri = S[F]
    normals = np.cross(Q[F[:, 1]] - Q[F[:, 0]], Q[F[:, 2]] - Q[F[:, 0]])
    lengths = np.linalg.norm(normals, axis=1)
    shade = np.abs(normals[:, 2]) / np.maximum(lengths, 1e-300)
    light = 0.35 + 0.65 * shade
    colors = np.clip(np.asarray(face_colors, float) * light[:, None], 0, 255)
    for f in np.argsort(tri[:, :, 2].mean(axis=1)):
        (x0, y0, z0), (x1, y1, z1), (x2, y2, z2) = tri[f]
        xmin, xmax = int(max(0, np.floor(min(x0, x1, x2)))), int(min(size - 1, np.ceil(max(x0, x1, x2))))
        ymin, ymax = int(max(0, np.floor(min(y0, y1, y2)))), int(min(size - 1, np.ceil(max(y0, y1, y2))))
        if xmin > xmax or ymin > ymax:
            continue
        area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
        if abs(area) < 1e-12:
            continue
        xs, ys = np.meshgrid(np.arange(xmin, xmax + 1) + 0.5, np.arange(ymin, ymax + 1) + 0.5)
        w0 = ((x1 - xs) * (y2 - ys) - (x2 - xs) * (y1 - ys)) / area
        w1 = ((x2 - xs) * (y0 - ys) - (x0 - xs) * (y2 - ys)) / area
        w2 = 1.0 - w0 - w1
        inside = (w0 >= -1e-9) & (w1 >= -1e-9) & (w2 >= -1e-9)
        z = w0 * z0 + w1 * z1 + w2 * z2
        region = depth[ymin:ymax + 1, xmin:xmax + 1]
        visible = inside & (z > region)
        region[visible] = z[visible]
        image[ymin:ymax + 1, xmin:xmax + 1][visible] = colors[f]
    for line, rgb, width in polylines:
        P = to_screen(line)
        for a, b in zip(P[:-1], P[1:]):
            _segment(image, a[:2], b[:2], rgb, width)
    for pts, rgb, radius in points:
        for p in to_screen(pts):
            _disc(image, p[:2], rgb, radius)
    return image


def _segment(image, a, b, rgb, width):
    steps = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) + 1
    for t in np.linspace(0.0, 1.0, steps + 1):
        _disc(image, a + t * (b - a), rgb, width / 2.0)


def _disc(image, centre, rgb, radius):
    size_y, size_x, _ = image.shape
    r = int(np.ceil(radius))
    cx, cy = int(round(centre[0])), int(round(centre[1]))
    for y in range(max(0, cy - r), min(size_y, cy + r + 1)):
        for x in range(max(0, cx - r), min(size_x, cx + r + 1)):
            if (x - cx) ** 2 + (y - cy) ** 2 <= radius * radius + 0.25:
                image[y, x] = rgb
