"""Small procedural meshes with known geometry for the Python tests (outward, CCW faces)."""

import numpy as np


def icosphere(radius=1.0, subdivisions=3):
    t = (1.0 + 5 ** 0.5) / 2.0
    V = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    F = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    V = [np.array(v, float) / np.linalg.norm(v) for v in V]
    for _ in range(subdivisions):
        midpoint = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                m = V[a] + V[b]
                V.append(m / np.linalg.norm(m))
                midpoint[key] = len(V) - 1
            return midpoint[key]

        new_faces = []
        for a, b, c in F:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new_faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        F = new_faces
    return radius * np.array(V), np.array(F, dtype=np.int32)


def grid_box(size=(1.0, 1.0, 1.0), n=8):
    """Axis-aligned box with each side split into n by n quads (two triangles each)."""
    sx, sy, sz = size
    V, F, index = [], [], {}

    def vertex(p):
        key = tuple(np.round(p, 9))
        if key not in index:
            index[key] = len(V)
            V.append(p)
        return index[key]

    for axis in range(3):
        for sign in (-1.0, 1.0):
            u_axis, v_axis = [(1, 2), (2, 0), (0, 1)][axis]
            if sign < 0:
                u_axis, v_axis = v_axis, u_axis
            for i in range(n):
                for j in range(n):
                    corners = []
                    for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        p = np.zeros(3)
                        p[axis] = sign * 0.5
                        p[u_axis] = (i + du) / n - 0.5
                        p[v_axis] = (j + dv) / n - 0.5
                        corners.append(vertex(p * np.array([sx, sy, sz])))
                    a, b, c, d = corners
                    F += [(a, b, c), (a, c, d)]
    return np.array(V), np.array(F, dtype=np.int32)


def rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def waisted_tube(length=4.0, radius=0.5, waist=0.45, segments=48, stations=97):
    """Closed tube along z whose radius narrows sharply at z = 0 (a concave crease ring where a
    person would cut it in two). Returns V, F and the vertex indices of the waist ring."""
    z = np.linspace(-length / 2, length / 2, stations)
    r = radius * (1.0 - waist * np.exp(-(z / 0.12) ** 2))
    # Hemispherical ends, so the only crease is the waist.
    end = np.clip((np.abs(z) - (length / 2 - radius)) / radius, 0.0, 0.995)
    r = r * np.sqrt(1.0 - end ** 2)
    angles = 2 * np.pi * np.arange(segments) / segments
    V = [(r[s] * np.cos(a), r[s] * np.sin(a), z[s]) for s in range(stations) for a in angles]
    V += [(0.0, 0.0, z[0] - 0.01), (0.0, 0.0, z[-1] + 0.01)]
    bottom, top = len(V) - 2, len(V) - 1
    F = []
    for s in range(stations - 1):
        for k in range(segments):
            a, b = s * segments + k, s * segments + (k + 1) % segments
            c, d = b + segments, a + segments
            F += [(a, b, c), (a, c, d)]
    for k in range(segments):
        F.append((bottom, (k + 1) % segments, k))
        last = (stations - 1) * segments
        F.append((top, last + k, last + (k + 1) % segments))
    middle = stations // 2
    return np.array(V), np.array(F, dtype=np.int32), np.arange(middle * segments, (middle + 1) * segments)
