"""Mesh input: arrays and OFF / OBJ / PLY files (polygons are fan-triangulated)."""

from dataclasses import dataclass, field

import numpy as np

from . import _native
from ._arrays import as_faces, as_vertices


@dataclass(frozen=True)
class Mesh:
    """A triangle mesh as arrays.

    V: #V by 3 float64 positions. F: #F by 3 int32 triangles.
    face_source: #F int32, the polygon of the file each triangle comes from (identity for
    triangle input).
    native: the native mesh built when the file was read (a _native.MeshHandle) or None; while
    it lives, features and segmentation of these V and F reuse it instead of building their own.
    """

    V: np.ndarray
    F: np.ndarray
    face_source: np.ndarray
    native: object = field(default=None, compare=False, repr=False)

    def __reduce__(self):
        # Pickled and copied without the native mesh (a process-local object): the arrays alone.
        return (Mesh, (self.V, self.F, self.face_source))

    @property
    def num_vertices(self):
        return len(self.V)

    @property
    def num_faces(self):
        return len(self.F)


def validate_mesh(V, F):
    """Check V and F as a triangle mesh; return (#V, #E, #F).

    Raises ValueError naming what is wrong: shapes or dtypes, empty mesh, NaN/inf coordinates,
    an index out of range, a repeated index in a face, a non-manifold face OpenMesh cannot add.
    Holes and several connected components are valid.
    """
    return _native.validate_mesh(as_vertices(V), as_faces(F))


def mesh_edges(V, F):
    """#E by 2 int32 edges (a < b) in the order of the edge features."""
    return _native.mesh_edges(as_vertices(V), as_faces(F))


def load_mesh(path):
    """Read and validate an OFF, OBJ or PLY file (format from the extension); returns Mesh."""
    V, F, face_source, native = _native.load_mesh_file(str(path), with_handle=True)
    return Mesh(V=V, F=F, face_source=face_source, native=native)
