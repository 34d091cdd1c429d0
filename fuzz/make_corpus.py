"""Write the seed corpus fuzz/corpus/<target>/: a few small valid and broken inputs per target,
made here (no shared data). Run from anywhere: python3 fuzz/make_corpus.py."""

import json
import math
import os
import random
import shutil
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(HERE, "corpus")
DEFAULT_MODEL = os.path.join(HERE, "..", "addon", "meshseg", "models", "default_boundary_model.json")

TETRA_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TETRA_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def off(V, F, header="OFF"):
    lines = [header, f"{len(V)} {len(F)} 0"]
    lines += [" ".join(map(str, v)) for v in V]
    lines += [f"{len(f)} " + " ".join(map(str, f)) for f in F]
    return ("\n".join(lines) + "\n").encode()


def obj(V, F):
    lines = ["# tetra", "o tetra"] + ["v " + " ".join(map(str, v)) for v in V]
    lines += ["f " + " ".join(str(i + 1) for i in f) for f in F]
    return ("\n".join(lines) + "\n").encode()


def ply_header(fmt, nv, nf, vertex_props=("float x", "float y", "float z"),
               face_list="uchar int", extra=""):
    head = ["ply", f"format {fmt} 1.0", "comment seed", f"element vertex {nv}"]
    head += [f"property {p}" for p in vertex_props]
    head += [f"element face {nf}", f"property list {face_list} vertex_indices"]
    return ("\n".join(head) + "\n" + extra + "end_header\n").encode()


def ply_ascii(V, F):
    body = "".join(" ".join(map(str, v)) + "\n" for v in V)
    body += "".join(f"{len(f)} " + " ".join(map(str, f)) + "\n" for f in F)
    return ply_header("ascii", len(V), len(F)) + body.encode()


def ply_binary(V, F, endian):
    e = "<" if endian == "little" else ">"
    body = b"".join(struct.pack(e + "3f", *v) for v in V)
    body += b"".join(struct.pack(e + "B3i", len(f), *f) for f in F)
    return ply_header(f"binary_{endian}_endian", len(V), len(F)) + body


def ply_rich(endian):
    """Doubles, a list property on vertices, an ushort count list, an edge element to skip."""
    e = "<" if endian == "little" else ">"
    extra = "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
    head = ply_header(f"binary_{endian}_endian", 4, 4,
                      vertex_props=("double x", "double y", "double z", "list uchar float uv"),
                      face_list="ushort uint", extra=extra)
    body = b"".join(struct.pack(e + "3dBff", *v, 2, 0.5, 0.5) for v in TETRA_V)
    body += b"".join(struct.pack(e + "H3I", 3, *f) for f in TETRA_F)
    body += struct.pack(e + "2i", 0, 1)
    return head + body


def pc2(frames, version=1, magic=b"POINTCACHE2\0"):
    points = len(frames[0]) if frames else 0
    out = struct.pack("<12siiffi", magic, version, points, 0.0, 1.0, len(frames))
    return out + b"".join(struct.pack("<3f", *p) for f in frames for p in f)


def mdd(frames):
    out = struct.pack(">ii", len(frames), len(frames[0]))
    out += b"".join(struct.pack(">f", k) for k in range(len(frames)))
    return out + b"".join(struct.pack(">3f", *p) for f in frames for p in f)


def moved(V, dz):
    return [(x, y, z + dz * x) for x, y, z in V]


def model_seeds():
    with open(DEFAULT_MODEL) as f:
        model = json.load(f)
    small = dict(model, stumps=model["stumps"][:2], rounds=2)
    small["training"] = {k: model["training"][k] for k in ("feature_options", "feature_version")}
    text = json.dumps(small).encode()
    wrong_rounds = json.dumps(dict(small, rounds=3)).encode()
    bad_stump = json.dumps(dict(small, stumps=[{"feature": 1.5, "threshold": 0, "polarity": 1,
                                                "alpha": 1}], rounds=1)).encode()
    list_threshold = json.loads(text)  # regression (tests/python/test_fuzz_regressions.py)
    for stump in list_threshold["stumps"]:
        stump["threshold"] = [0.5, 0.7]
    return {"small.json": text, "list_threshold.json": json.dumps(list_threshold).encode(), "truncated.json": text[: len(text) // 2],
            "wrong_rounds.json": wrong_rounds, "bad_stump.json": bad_stump,
            "not_model.json": b'{"format": "other"}', "list.json": b"[1, 2, 3]",
            "nested.json": b"[" * 200 + b"]" * 200}


def mesh_bytes(extra=b""):
    """Inputs of fuzz_inputs.h arrays_from_bytes: shape, scale, a, b, then (soup only) sizes and
    positions, one byte per vertex and per face (0: unchanged), then segment()'s flags,
    threshold, snake iterations, H frequency and phase (fuzz_inputs.h segment_from_bytes), then
    `extra` (H noise, frame motion)."""
    rng = random.Random(18)
    seeds = {}

    def counts(shape, a, b):
        a, b = 1 + a % 8, 1 + b % 6
        if shape == 1:
            return 2 * (a + 1), 2 * a
        if shape == 2:
            return (a + 1) * (b + 1), 2 * a * b
        if shape == 3:
            around = a + 2
            return around * (b + 1) + 2, 2 * around * b + 2 * around
        return 3, 1

    def seed(shape, scale, a, b, vertex_kinds=None, face_kinds=None, flags=0, threshold=192,
             frequency=5, keep=0x0f):
        nv, nf = counts(shape, a, b)
        body = bytes([shape, scale, a, b])
        body += bytes(vertex_kinds or [0] * nv) + bytes(face_kinds or [0] * nf)
        return body + bytes([flags, threshold, 20, keep, frequency, 128, 0]) + extra

    for shape, name in [(1, "strip"), (2, "grid"), (3, "tube"), (4, "triangle")]:
        for scale in (0, 1, 2):  # 1, 1e-30, 1e15
            seeds[f"{name}_scale{scale}"] = seed(shape, scale, 5, 4)
    seeds["tube_snake_levels"] = seed(3, 0, 6, 5, flags=0x01 | 0x04 | 0x08, keep=0x3f)
    seeds["tube_default_filters"] = seed(3, 0, 6, 5, flags=0x01, keep=0)
    nv, nf = counts(3, 6, 5)
    # kind 1 (+ 3 noise bytes), 170 (+ the vertex to copy), 210 (flattened), 235 (shrunk)
    noisy = [b for _ in range(nv) for b in [1] + [rng.randrange(256) for _ in range(3)]]
    seeds["tube_noisy"] = seed(3, 0, 6, 5, vertex_kinds=noisy)
    odd = [b for _ in range(nv) for b in rng.choice([[0], [0], [0], [170, rng.randrange(nv)],
                                                     [210], [235]])]
    seeds["tube_duplicates_slivers"] = seed(3, 5, 6, 5, vertex_kinds=odd)
    seeds["tube_user_region"] = seed(3, 0, 6, 5, flags=0x41)
    nv, nf = counts(2, 5, 4)
    seeds["grid_flipped_dropped"] = seed(2, 0, 5, 4,
                                         face_kinds=[rng.choice([0, 0, 241, 251]) for _ in range(nf)])
    # a soup: 6 vertices on the grid, 4 faces
    soup = bytes([0, 0, 0, 0, 6, 4]) + bytes(rng.randrange(5) for _ in range(18))
    soup += bytes([0, 1, 2, 0, 2, 3, 0, 3, 4, 1, 4, 5]) + bytes(10)
    seeds["soup"] = soup
    seeds["random"] = bytes(rng.randrange(256) for _ in range(64))
    return seeds


def main():
    bad_off = {
        "tetra.off": off(TETRA_V, TETRA_F),
        "quad.off": off([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], [(0, 1, 2, 3)]),
        "comments.off": b"# c\nOFF # x\n\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3 255 0 0\n",
        "counts_next_line.off": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "absurd.off": b"OFF\n999999999999 1 0\n0 0 0\n",
        "negative_index.off": off(TETRA_V, [(0, 1, -1)]),
        "nan.off": b"OFF\n3 1 0\nnan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "truncated.off": off(TETRA_V, TETRA_F)[:40],
        "nonmanifold.off": off(TETRA_V + [(1, 1, 1)], TETRA_F + [(0, 1, 4)]),
    }
    targets = {
        "off": bad_off,
        "obj": {
            "tetra.obj": obj(TETRA_V, TETRA_F),
            "corners.obj": b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
                           b"f 1/1/1 2/1/1 3/1/1\nf -4//1 -2//1 -1//1\n",
            "quad.obj": b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n",
            "zero_index.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
            "no_faces.obj": b"v 0 0 0\nv 1 0 0\n",
            "huge_index.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n",
        },
        "ply": {
            "ascii.ply": ply_ascii(TETRA_V, TETRA_F),
            "binary_le.ply": ply_binary(TETRA_V, TETRA_F, "little"),
            "binary_be.ply": ply_binary(TETRA_V, TETRA_F, "big"),
            "rich_le.ply": ply_rich("little"),
            "rich_be.ply": ply_rich("big"),
            "absurd_be.ply": ply_header("binary_big_endian", 4000000000, 1) + bytes(49),
            "truncated_le.ply": ply_binary(TETRA_V, TETRA_F, "little")[:-7],
            "no_end_header.ply": b"ply\nformat ascii 1.0\nelement vertex 1\n",
            # regression (test_fuzz_regressions.cpp): a second face element
            "two_face_elements.ply": ply_header("ascii", 4, 1, extra="element face 1\nproperty "
                                                "list uchar int vertex_indices\n")
                                     + b"0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n",
        },
        "labels": {
            "faces.seg": b"0\n0\n1\n1\n",
            "crlf.seg": b" 3 \r\n\t-2\r\n7\r\n\r\n\r\n",
            "empty.seg": b"",
            "gap.seg": b"1\n\n2\n",
            "not_integer.seg": b"1\n2.5\n3x\n",
            "overflow.seg": b"2147483648\n-2147483649\n",
        },
        "mesh": mesh_bytes(),
        "segment": mesh_bytes(),
        # + frame count, per frame angle, shift, mode, then merge and split options
        "skeleton": mesh_bytes(extra=bytes([2, 200, 60, 0, 90, 30, 1, 1, 1, 2, 4])),
        "pc2": {
            "two_frames.pc2": pc2([TETRA_V, moved(TETRA_V, 0.5)]),
            "wrong_magic.pc2": pc2([TETRA_V], magic=b"POINTCACHE3\0"),
            "version2.pc2": pc2([TETRA_V], version=2),
            "truncated.pc2": pc2([TETRA_V, TETRA_V])[:-5],
            "extra.pc2": pc2([TETRA_V]) + b"\0\0\0\0",
            "nan.pc2": pc2([[(math.nan, 0, 0)] + TETRA_V[1:]]),
            "header_only.pc2": pc2([])[:20],
        },
        "mdd": {
            "two_frames.mdd": mdd([TETRA_V, moved(TETRA_V, 0.5)]),
            "truncated.mdd": mdd([TETRA_V, TETRA_V])[:-3],
            "extra.mdd": mdd([TETRA_V]) + b"\0",
            "inf.mdd": mdd([[(math.inf, 0, 0)] + TETRA_V[1:]]),
            "short.mdd": b"\0\0\0\1",
        },
        # Frames separated by NUL bytes (fuzz_obj_frames.py).
        "obj_frames": {
            "two.bin": obj(TETRA_V, TETRA_F) + b"\0" + obj(moved(TETRA_V, 1.0), TETRA_F),
            "three.bin": b"\0".join(obj(moved(TETRA_V, d), TETRA_F) for d in (0, 0.5, 1)),
            "count_changes.bin": obj(TETRA_V, TETRA_F) + b"\0" + obj(TETRA_V + [(2, 2, 2)],
                                                                      TETRA_F),
            "faces_change.bin": obj(TETRA_V, TETRA_F) + b"\0" + obj(TETRA_V, TETRA_F[::-1]),
        },
        "model": model_seeds(),
        "vertex_labels": {
            "tetra.txt": b"0\n0\n1\n1\n",
            "one_label.txt": b"5\n5\n5\n5\n",
            "short.txt": b"0\n1\n",
            "junk.txt": b"\xff\xfe0\n",
        },
    }
    shutil.rmtree(CORPUS, ignore_errors=True)
    for target, files in targets.items():
        os.makedirs(os.path.join(CORPUS, target))
        for name, data in files.items():
            with open(os.path.join(CORPUS, target, name), "wb") as f:
                f.write(data)
    print(f"wrote {sum(len(f) for f in targets.values())} seeds for {len(targets)} targets "
          f"in {CORPUS}")


if __name__ == "__main__":
    main()
