"""Errors of the Python layer. Native errors arrive as ValueError (bad input) and RuntimeError
(a computation failed) with the C++ message intact."""


class MeshsegError(RuntimeError):
    """A meshseg operation failed for a reason other than bad input."""
