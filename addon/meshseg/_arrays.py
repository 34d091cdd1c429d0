"""Checks at the Python boundary: shapes and dtypes become ValueError naming the array."""

import numpy as np


def as_vertices(V, name="V"):
    """#V by 3 float64 C-contiguous array from any real floating or integer array."""
    V = np.asarray(V)
    if V.dtype == object or not (np.issubdtype(V.dtype, np.floating) or np.issubdtype(V.dtype, np.integer)):
        raise ValueError(f"{name} must be a real numeric array (#V by 3), got dtype {V.dtype}")
    if V.ndim != 2 or V.shape[1] != 3:
        raise ValueError(f"{name} must have shape (#V, 3), got {V.shape}")
    return np.ascontiguousarray(V, dtype=np.float64)


def as_faces(F, name="F"):
    """#F by 3 int32 C-contiguous array from an integer array whose values fit in int32."""
    F = np.asarray(F)
    if not np.issubdtype(F.dtype, np.integer):
        raise ValueError(f"{name} must be an integer array (#F by 3), got dtype {F.dtype}")
    if F.ndim != 2 or F.shape[1] != 3:
        raise ValueError(f"{name} must have shape (#F, 3) (triangles), got {F.shape}")
    if F.size and (F.min() < np.iinfo(np.int32).min or F.max() > np.iinfo(np.int32).max):
        raise ValueError(f"{name} holds indices that do not fit in int32")
    return np.ascontiguousarray(F, dtype=np.int32)
