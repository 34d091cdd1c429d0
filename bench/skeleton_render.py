"""A small numpy renderer for looking at segmentations and skeletons: orthographic z-buffer
rasteriser with flat Lambert shading, skeleton drawn on top, PNG written with zlib. No
matplotlib or Blender needed.

    render_png(path, V, F, face_labels, points=C, edges=BE, view="front")
"""

import struct
import zlib

import numpy as np

VIEWS = {
    # (right, up) axes of the image in world coordinates; the viewer looks along right x up.
    "front": (np.array([1.0, 0, 0]), np.array([0, 1.0, 0])),
    "side": (np.array([0, 0, -1.0]), np.array([0, 1.0, 0])),
    "top": (np.array([1.0, 0, 0]), np.array([0, 0, -1.0])),
    "front_z": (np.array([1.0, 0, 0]), np.array([0, 0, 1.0])),
    "side_z": (np.array([0, 1.0, 0]), np.array([0, 0, 1.0])),
}


def write_png(path, image):
    """image: H by W by 3 uint8."""
    h, w, _ = image.shape
    raw = b"".join(b"\0" + image[y].tobytes() for y in range(h))

    def chunk(tag, data):
        body = tag + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    with open(path, "wb") as out:
        out.write(b"\x89PNG\r\n\x1a\n")
        out.write(chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)))
        out.write(chunk(b"IDAT", zlib.compress(raw, 6)))
        out.write(chunk(b"IEND", b""))


def palette(n):
    golden = 0.618033988749895
    out = []
    for i in range(n):
        h = (0.11 + i * golden) % 1.0
        s, v = 0.6 + 0.3 * ((i // 7) % 2), 0.95 - 0.2 * ((i // 3) % 2)
        k = np.array([5.0, 3.0, 1.0]) + h * 6.0
        out.append(v - v * s * np.clip(np.minimum(k % 6.0, 4.0 - k % 6.0), 0.0, 1.0))
    return np.array(out).reshape(-1, 3)


class Camera:
    def __init__(self, V, view, size):
        self.right, self.up = VIEWS[view]
        self.depth = np.cross(self.right, self.up)  # towards the viewer
        p = np.stack([V @ self.right, V @ self.up], axis=1)
        lo, hi = p.min(0), p.max(0)
        self.scale = 0.9 * size / max(hi - lo)
        self.centre = (lo + hi) / 2
        self.size = size

    def project(self, X):
        X = np.atleast_2d(X)
        x = (X @ self.right - self.centre[0]) * self.scale + self.size / 2
        y = self.size / 2 - (X @ self.up - self.centre[1]) * self.scale
        return np.stack([x, y, X @ self.depth], axis=1)


def rasterise(V, F, colors, camera):
    size = camera.size
    P = camera.project(V)
    image = np.full((size, size, 3), 255, np.uint8)
    zbuf = np.full((size, size), -np.inf)
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    N /= np.maximum(np.linalg.norm(N, axis=1, keepdims=True), 1e-30)
    light = camera.depth + 0.4 * camera.up + 0.3 * camera.right
    light /= np.linalg.norm(light)
    shade = 0.25 + 0.75 * np.abs(N @ light)
    for f in range(len(F)):
        a, b, c = P[F[f]]
        x0, x1 = int(max(0, np.floor(min(a[0], b[0], c[0])))), int(min(size - 1, np.ceil(max(a[0], b[0], c[0]))))
        y0, y1 = int(max(0, np.floor(min(a[1], b[1], c[1])))), int(min(size - 1, np.ceil(max(a[1], b[1], c[1]))))
        if x1 < x0 or y1 < y0:
            continue
        area = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
        if abs(area) < 1e-12:
            continue
        xs, ys = np.meshgrid(np.arange(x0, x1 + 1) + 0.5, np.arange(y0, y1 + 1) + 0.5)
        w0 = ((b[0] - xs) * (c[1] - ys) - (c[0] - xs) * (b[1] - ys)) / area
        w1 = ((c[0] - xs) * (a[1] - ys) - (a[0] - xs) * (c[1] - ys)) / area
        w2 = 1 - w0 - w1
        inside = (w0 >= -1e-9) & (w1 >= -1e-9) & (w2 >= -1e-9)
        if not inside.any():
            continue
        z = w0 * a[2] + w1 * b[2] + w2 * c[2]
        sub = zbuf[y0:y1 + 1, x0:x1 + 1]
        closer = inside & (z > sub)
        sub[closer] = z[closer]
        image[y0:y1 + 1, x0:x1 + 1][closer] = (255 * shade[f] * colors[f]).astype(np.uint8)
    return image


def draw_disc(image, x, y, r, color):
    h, w, _ = image.shape
    ys, xs = np.ogrid[:h, :w]
    image[(xs - x) ** 2 + (ys - y) ** 2 <= r * r] = color


def draw_line(image, p, q, color, width=1):
    n = int(max(abs(q[0] - p[0]), abs(q[1] - p[1]))) + 1
    for t in np.linspace(0, 1, n):
        x, y = p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])
        xi, yi = int(x), int(y)
        image[max(0, yi - width):yi + width + 1, max(0, xi - width):xi + width + 1] = color


def render(V, F, face_labels, points=None, edges=None, point_colors=None, view="front",
           size=400, extra_points=None):
    """Image with segment colours; skeleton (points, edges index pairs into points) on top;
    extra_points (e.g. the true joints) as small black discs."""
    n = int(face_labels.max()) + 1 if len(face_labels) else 1
    colors = palette(n)[face_labels]
    camera = Camera(V, view, size)
    image = rasterise(V, F, colors, camera)
    if points is not None and len(points):
        P = camera.project(points)
        if edges is not None:
            for a, b in edges:
                draw_line(image, P[a], P[b], (20, 20, 20), 1)
        for i, p in enumerate(P):
            color = (200, 0, 0) if point_colors is None else point_colors[i]
            draw_disc(image, p[0], p[1], 4, color)
    if extra_points is not None and len(extra_points):
        for p in camera.project(extra_points):
            draw_disc(image, p[0], p[1], 2.5, (0, 0, 0))
    return image


def render_png(path, V, F, face_labels, **kwargs):
    write_png(path, render(V, F, face_labels, **kwargs))


def montage(images, columns):
    h, w, _ = images[0].shape
    rows = (len(images) + columns - 1) // columns
    out = np.full((rows * h, columns * w, 3), 255, np.uint8)
    for i, im in enumerate(images):
        r, c = divmod(i, columns)
        out[r * h:(r + 1) * h, c * w:(c + 1) * w] = im
    return out
