#!/usr/bin/python3
"""Make the bundled sample meshes in blend_samples/ (our own procedural shapes, no third-party
data). Run: /usr/bin/python3 scripts/make_samples.py  (deterministic; rewrites the files).

- arm.off: a closed tube swept along a bent centre line (upper arm, elbow, forearm) whose radius
  narrows at the shoulder and the elbow, so it has two concave waists where a human would cut.
"""

import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLES = os.path.join(os.path.dirname(HERE), "blend_samples")


def swept_tube(centre, radius, segments):
    """Closed tube around the polyline `centre` (#S by 3) with per-station radius; end caps are
    fans around one vertex each. Faces are counter-clockwise seen from outside."""
    S = len(centre)
    tangents = np.gradient(centre, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    # Parallel-transported frame, so the rings do not twist.
    normal = np.cross(tangents[0], [0.0, 0.0, 1.0])
    if np.linalg.norm(normal) < 1e-6:
        normal = np.cross(tangents[0], [0.0, 1.0, 0.0])
    normal /= np.linalg.norm(normal)
    angles = 2.0 * np.pi * np.arange(segments) / segments
    rings = []
    for s in range(S):
        t = tangents[s]
        normal = normal - normal.dot(t) * t
        normal /= np.linalg.norm(normal)
        binormal = np.cross(t, normal)
        ring = centre[s] + radius[s] * (np.cos(angles)[:, None] * normal + np.sin(angles)[:, None] * binormal)
        rings.append(ring)
    V = np.vstack(rings + [centre[0][None], centre[-1][None]])
    start, end = S * segments, S * segments + 1
    F = []
    for s in range(S - 1):
        for k in range(segments):
            a = s * segments + k
            b = s * segments + (k + 1) % segments
            c = (s + 1) * segments + (k + 1) % segments
            d = (s + 1) * segments + k
            F += [(a, b, c), (a, c, d)]
    for k in range(segments):
        F.append((start, (k + 1) % segments, k))
        F.append((end, (S - 1) * segments + k, (S - 1) * segments + (k + 1) % segments))
    return V, np.array(F, dtype=np.int32)


def arm():
    stations = 120
    s = np.linspace(0.0, 1.0, stations)
    # Upper arm along +x, elbow at s = 0.5 bending 70 degrees towards +y.
    bend = np.radians(70.0)
    theta = bend / (1.0 + np.exp(-(s - 0.5) / 0.03))
    step = np.gradient(s) * 2.0
    centre = np.zeros((stations, 3))
    centre[1:, 0] = np.cumsum((np.cos(theta) * step)[1:])
    centre[1:, 1] = np.cumsum((np.sin(theta) * step)[1:])
    radius = (0.16 - 0.05 * np.exp(-((s - 0.12) / 0.04) ** 2) - 0.06 * np.exp(-((s - 0.5) / 0.04) ** 2)
              - 0.03 * s)
    # Rounded ends.
    radius *= np.sqrt(np.clip(1.0 - ((np.abs(s - 0.5) - 0.46) / 0.04).clip(0.0) ** 2, 0.05, 1.0))
    return swept_tube(centre, radius, segments=48)


def write_off(path, V, F):
    with open(path, "w") as out:
        out.write(f"OFF\n{len(V)} {len(F)} 0\n")
        np.savetxt(out, V, fmt="%.6f")
        np.savetxt(out, np.column_stack([np.full(len(F), 3), F]), fmt="%d")


def main():
    os.makedirs(SAMPLES, exist_ok=True)
    V, F = arm()
    write_off(os.path.join(SAMPLES, "arm.off"), V, F)
    print(f"wrote blend_samples/arm.off: {len(V)} vertices, {len(F)} triangles")
    return 0


if __name__ == "__main__":
    sys.exit(main())
