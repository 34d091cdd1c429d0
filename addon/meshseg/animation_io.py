"""Animated-mesh input (SPEC 6): one connectivity and K frames of vertex positions.

Sources: arrays, PC2 and MDD point caches, and a folder of OBJ (or OFF/PLY) frames. Every
reader returns float64 frames of shape (K, #V, 3); the connectivity comes from the mesh file
(or, for a folder, from its first frame). Everything here is plain numpy and needs no Blender.

Errors are ValueError naming what is wrong: a vertex count or a face list that changes
between frames, a truncated or malformed cache, a NaN or infinite position, no frame at all.
A single frame is valid (the skeleton then comes from a static segmentation).
"""

import os
import re
import struct

import numpy as np

from ._arrays import as_faces

PC2_MAGIC = b"POINTCACHE2\0"
PC2_HEADER = struct.Struct("<12siiffi")  # magic, version, numPoints, startFrame, sampleRate, numSamples
MDD_HEADER = struct.Struct(">ii")  # numFrames, numPoints
MESH_EXTENSIONS = (".obj", ".off", ".ply")


def as_frames(frames, num_vertices=None, name="frames"):
    """(K, #V, 3) float64 C-contiguous frames from an array or a list of #V by 3 arrays.

    A single #V by 3 array is one frame. Raises ValueError for a ragged list (a frame whose
    vertex count differs, naming it), a wrong shape, a count that differs from num_vertices,
    no frame, or a NaN / infinite position (naming the frame and vertex)."""
    if isinstance(frames, (list, tuple)):
        if not frames:
            raise ValueError(f"{name}: no frames")
        arrays = [np.asarray(f) for f in frames]
        for k, a in enumerate(arrays):
            if a.ndim != 2 or a.shape[1] != 3:
                raise ValueError(f"{name}: frame {k} must have shape (#V, 3), got {a.shape}")
            if a.shape[0] != arrays[0].shape[0]:
                raise ValueError(f"{name}: frame {k} has {a.shape[0]} vertices, frame 0 has "
                                 f"{arrays[0].shape[0]} (the vertex count must not change)")
        frames = np.stack(arrays)
    frames = np.asarray(frames)
    if frames.dtype == object or not (np.issubdtype(frames.dtype, np.floating)
                                      or np.issubdtype(frames.dtype, np.integer)):
        raise ValueError(f"{name} must be a real numeric array (K, #V, 3), got dtype {frames.dtype}")
    if frames.ndim == 2:
        frames = frames[None]
    if frames.ndim != 3 or frames.shape[2] != 3:
        raise ValueError(f"{name} must have shape (K, #V, 3), got {frames.shape}")
    if frames.shape[0] == 0:
        raise ValueError(f"{name}: no frames")
    if frames.shape[1] == 0:
        raise ValueError(f"{name}: frames have no vertices")
    if num_vertices is not None and frames.shape[1] != num_vertices:
        raise ValueError(f"{name} have {frames.shape[1]} vertices per frame but the mesh has "
                         f"{num_vertices}")
    frames = np.ascontiguousarray(frames, dtype=np.float64)
    if not np.isfinite(frames).all():  # located only when there is one (all(axis=2) is slow)
        finite = np.isfinite(frames).all(axis=2)
        k, v = np.argwhere(~finite)[0]
        raise ValueError(f"{name}: frame {k} vertex {v} has a non-finite position "
                         f"{tuple(frames[k, v])}")
    return frames


def _open_cache(path, what):
    try:
        return open(path, "rb")
    except FileNotFoundError:
        raise ValueError(f"{path}: no such {what} file") from None
    except IsADirectoryError:
        raise ValueError(f"{path}: is a directory, not a {what} file") from None


# Frames converted to float64 per read: the float32 file is never held whole next to the
# float64 frames (a 100k-vertex, 250-frame cache is 0.3 GB as float32, 0.6 GB as float64).
_FRAMES_PER_READ = 16


def _read_frames_streamed(f, path, count, points, dtype):
    """count frames of points * 3 values of dtype (a float32 numpy dtype) from the open file f,
    straight into a (count, points, 3) float64 array, a few frames at a time through one
    reused buffer; each block is checked for non-finite positions as it is read (ValueError
    naming frame and vertex)."""
    frames = np.empty((count, points, 3), dtype=np.float64)
    buffer = np.empty(3 * points * min(count, _FRAMES_PER_READ), dtype=dtype)
    for k0 in range(0, count, _FRAMES_PER_READ):
        k1 = min(count, k0 + _FRAMES_PER_READ)
        block = buffer[:3 * points * (k1 - k0)]
        if f.readinto(memoryview(block).cast("B")) != block.nbytes:
            raise ValueError(f"{path}: truncated cache while reading frame {k0}")
        if not np.isfinite(block).all():  # located only when there is one (all(axis=2) is slow)
            k, v = np.argwhere(~np.isfinite(block.reshape(k1 - k0, points, 3)).all(axis=2))[0]
            raise ValueError(f"{path}: frame {k0 + k} vertex {v} has a non-finite position "
                             f"{tuple(block.reshape(k1 - k0, points, 3)[k, v].astype(np.float64))}")
        frames[k0:k1] = block.reshape(k1 - k0, points, 3)
    return frames


def read_pc2(path):
    """Frames of a PC2 point cache (little-endian: "POINTCACHE2\\0", int32 version,
    int32 numPoints, float32 startFrame, float32 sampleRate, int32 numSamples, then
    numSamples * numPoints * 3 float32). Returns (frames (K, #V, 3) float64, info dict with
    start_frame and sample_rate). The frames are read as a stream: the file is not held in
    memory besides them."""
    with _open_cache(path, "PC2") as f:
        size = os.fstat(f.fileno()).st_size
        data = f.read(PC2_HEADER.size)
        if len(data) < PC2_HEADER.size:
            raise ValueError(f"{path}: truncated PC2 cache ({len(data)} bytes, the header alone "
                             f"is {PC2_HEADER.size})")
        magic, version, points, start, rate, samples = PC2_HEADER.unpack_from(data)
        if magic != PC2_MAGIC:
            raise ValueError(f"{path}: not a PC2 cache (header starts {magic!r}, expected "
                             f"{PC2_MAGIC!r})")
        if version != 1:
            raise ValueError(f"{path}: PC2 version {version}, only version 1 exists")
        if points <= 0 or samples <= 0:
            raise ValueError(f"{path}: malformed PC2 header ({points} points, {samples} "
                             "samples)")
        expected = PC2_HEADER.size + 12 * points * samples
        if size < expected:
            raise ValueError(f"{path}: truncated PC2 cache: the header promises {samples} "
                             f"samples of {points} points ({expected} bytes), the file has "
                             f"{size} bytes")
        if size > expected:
            raise ValueError(f"{path}: malformed PC2 cache: {size - expected} bytes after the "
                             f"{samples} samples of {points} points the header promises")
        frames = _read_frames_streamed(f, path, samples, points, np.dtype("<f4"))
    return frames, {"start_frame": start, "sample_rate": rate}


def write_pc2(path, frames, start_frame=0.0, sample_rate=1.0):
    """Write frames (K, #V, 3) as a PC2 cache (float32)."""
    frames = as_frames(frames)
    with open(path, "wb") as out:
        out.write(PC2_HEADER.pack(PC2_MAGIC, 1, frames.shape[1], start_frame, sample_rate,
                                  frames.shape[0]))
        out.write(frames.astype("<f4").tobytes())


def read_mdd(path):
    """Frames of an MDD point cache (big-endian: int32 numFrames, int32 numPoints, numFrames
    float32 times, then per frame numPoints * 3 float32). Returns (frames, info dict with
    times)."""
    with _open_cache(path, "MDD") as f:
        size = os.fstat(f.fileno()).st_size
        data = f.read(MDD_HEADER.size)
        if len(data) < MDD_HEADER.size:
            raise ValueError(f"{path}: truncated MDD cache ({len(data)} bytes, the header alone "
                             "is 8)")
        count, points = MDD_HEADER.unpack_from(data)
        if count <= 0 or points <= 0:
            raise ValueError(f"{path}: malformed MDD header ({count} frames, {points} points)")
        expected = MDD_HEADER.size + 4 * count + 12 * count * points
        if size < expected:
            raise ValueError(f"{path}: truncated MDD cache: the header promises {count} frames "
                             f"of {points} points ({expected} bytes), the file has {size} bytes")
        if size > expected:
            raise ValueError(f"{path}: malformed MDD cache: {size - expected} bytes after the "
                             f"{count} frames of {points} points the header promises")
        times = np.fromfile(f, dtype=">f4", count=count)
        frames = _read_frames_streamed(f, path, count, points, np.dtype(">f4"))
    return frames, {"times": times.astype(np.float64)}


def write_mdd(path, frames, times=None):
    """Write frames (K, #V, 3) as an MDD cache (float32, times 0, 1, ... unless given)."""
    frames = as_frames(frames)
    times = np.arange(len(frames), dtype=np.float64) if times is None else np.asarray(times)
    with open(path, "wb") as out:
        out.write(MDD_HEADER.pack(frames.shape[0], frames.shape[1]))
        out.write(times.astype(">f4").tobytes())
        out.write(frames.astype(">f4").tobytes())


def natural_key(name):
    """Sort key that orders frame2 before frame10."""
    return [int(part) if part.isdigit() else part.lower() for part in re.split(r"(\d+)", name)]


def mesh_frame_files(directory):
    """Mesh files of a folder of frames, in natural order (ValueError when there is none)."""
    if not os.path.isdir(directory):
        raise ValueError(f"{directory}: not a directory")
    names = [n for n in os.listdir(directory) if n.lower().endswith(MESH_EXTENSIONS)]
    if not names:
        raise ValueError(f"{directory}: no .obj/.off/.ply frame files")
    return [os.path.join(directory, n) for n in sorted(names, key=natural_key)]


def read_mesh_frames(paths, F=None):
    """Frames from mesh files that share one connectivity. F: the faces every file must have
    (those of the first file when None). Returns (F, frames). ValueError names the first file
    whose vertex count or face list differs."""
    from .mesh import load_mesh

    paths = list(paths)
    if not paths:
        raise ValueError("no frame files")
    frames = None  # filled frame by frame: the frames are held once, not as a list and a copy
    for k, path in enumerate(paths):
        mesh = load_mesh(path)
        if F is None:
            F = mesh.F
        if frames is None:
            frames = np.empty((len(paths), len(mesh.V), 3), dtype=np.float64)
        elif len(mesh.V) != frames.shape[1]:
            raise ValueError(f"{path}: frame {k} has {len(mesh.V)} vertices, frame 0 has "
                             f"{frames.shape[1]} (the vertex count must not change)")
        if mesh.F.shape != F.shape or not np.array_equal(mesh.F, F):
            raise ValueError(f"{path}: frame {k} has other faces than the mesh ({len(mesh.F)} "
                             f"faces against {len(F)}): the connectivity must not change")
        frames[k] = mesh.V
    return as_faces(F), as_frames(frames, name="frames")


def read_frames(source, F=None, num_vertices=None):
    """Frames from a PC2 (.pc2) or MDD (.mdd) cache or a folder of mesh frames.

    F, num_vertices: the mesh the frames belong to; a folder's frames must have exactly these
    faces, a cache's point count must equal num_vertices (ValueError otherwise). Returns
    (F or the folder's faces, frames (K, #V, 3) float64)."""
    source = os.fspath(source)
    if os.path.isdir(source):
        F, frames = read_mesh_frames(mesh_frame_files(source), F)
    else:
        ext = os.path.splitext(source)[1].lower()
        if ext == ".pc2":
            frames, _ = read_pc2(source)
        elif ext == ".mdd":
            frames, _ = read_mdd(source)
        elif ext in MESH_EXTENSIONS:
            F, frames = read_mesh_frames([source], F)
        else:
            raise ValueError(f"{source}: unknown frame source (expected .pc2, .mdd, a mesh file "
                             "or a folder of mesh frames)")
    if num_vertices is not None and frames.shape[1] != num_vertices:
        raise ValueError(f"{source}: {frames.shape[1]} vertices per frame but the mesh has "
                         f"{num_vertices}")
    return F, frames


def load_sequence(mesh_path, frames_source=None):
    """(F, frames) of an animated mesh: the mesh file gives the connectivity; frames_source (a
    cache or a folder) the positions. Without frames_source the mesh alone is one frame."""
    from .mesh import load_mesh

    mesh = load_mesh(mesh_path)
    if frames_source is None:
        return mesh.F, as_frames(mesh.V[None])
    return read_frames(frames_source, F=mesh.F, num_vertices=len(mesh.V))
