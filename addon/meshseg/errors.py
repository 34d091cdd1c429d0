"""Errors of the Python layer. Native errors arrive as ValueError (bad input) and RuntimeError
(a computation failed) with the C++ message intact; a native call whose Progress was cancelled
raises _native.Cancelled, which the wrappers (features, segmentation) raise as Cancelled."""


class MeshsegError(RuntimeError):
    """A meshseg operation failed for a reason other than bad input."""


class Cancelled(MeshsegError):
    """The work was cancelled (Progress.cancel(), or a stage callback); it returned nothing and
    changed nothing."""
