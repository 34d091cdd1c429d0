"""How every operator ends on a failure: one report, {'CANCELLED'}, nothing written. Shared by
the operators and the modal worker (both import it; it imports neither)."""

import traceback

from ..animation import SkeletonCancelled
from ..errors import Cancelled, MeshsegError


def report_failure(operator, error, what):
    """Turn any exception into a report; unexpected ones also print their traceback."""
    if isinstance(error, (Cancelled, SkeletonCancelled)):
        operator.report({'WARNING'}, f"{what} cancelled; nothing was changed")
        return {'CANCELLED'}
    message = str(error) or type(error).__name__
    if "non-manifold" in message:
        message += (" (the faces are triangles of the mesh; Select > Select All by Trait > "
                    "Non Manifold shows where)")
    if not isinstance(error, (ValueError, MeshsegError, RuntimeError, OSError)):
        traceback.print_exc()
        message = f"{type(error).__name__}: {message}"
    operator.report({'ERROR'}, f"{what} failed, nothing was changed: {message}")
    return {'CANCELLED'}
