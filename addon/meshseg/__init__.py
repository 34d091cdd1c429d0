"""meshseg: learned mesh segmentation and kinematic skeletons from animated meshes.

The package works in plain Python 3 (``import meshseg`` needs numpy and the compiled module
``meshseg._native``, nothing from Blender) and is also the Blender add-on: Blender calls
``register()``, which is the only place the bpy code in ``meshseg.blender`` is imported. In
Blender a compiled module that cannot load is not an import error: NATIVE_IMPORT_ERROR says
why, and the add-on registers only what tells the user.
"""

bl_info = {
    "name": "meshseg",
    "author": "meshseg developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > meshseg",
    "description": "Segment meshes with a learned boundary function; rig mesh animations",
    "category": "Mesh",
}

__version__ = "0.1.0"

import sys  # noqa: E402

# In Blender the add-on must register even when the compiled module cannot load (another
# platform or Python, a missing library): it then says what is wrong instead of failing with a
# traceback. Outside Blender the ImportError is raised as before.
NATIVE_IMPORT_ERROR = None  # str: why meshseg._native did not load (in Blender only)

try:
    from .errors import MeshsegError  # noqa: E402
    from .mesh import load_mesh, validate_mesh, mesh_edges, Mesh  # noqa: E402
    from .features import (  # noqa: E402
        EdgeFeatureResult,
        criterion_names,
        edge_feature_names,
        edge_features,
        feature_option_defaults,
        feature_option_help,
    )
    from .animation import SkeletonResult, SkeletonCancelled, extract_skeleton, save_skeleton  # noqa: E402
    from .animation_io import load_sequence, read_frames, read_mdd, read_pc2  # noqa: E402
except ImportError as _error:
    if "bpy" not in sys.modules:
        raise
    NATIVE_IMPORT_ERROR = f"{type(_error).__name__}: {_error}"

__all__ = [
    "MeshsegError",
    "Mesh",
    "load_mesh",
    "validate_mesh",
    "mesh_edges",
    "EdgeFeatureResult",
    "criterion_names",
    "edge_feature_names",
    "edge_features",
    "feature_option_defaults",
    "feature_option_help",
    "SkeletonResult",
    "SkeletonCancelled",
    "extract_skeleton",
    "save_skeleton",
    "load_sequence",
    "read_frames",
    "read_pc2",
    "read_mdd",
]


def __getattr__(name):
    """Without the compiled module (in Blender), its names say why instead of AttributeError."""
    if NATIVE_IMPORT_ERROR is not None and name in __all__:
        raise ImportError(f"meshseg.{name} needs the compiled module, which did not load: "
                          f"{NATIVE_IMPORT_ERROR}")
    raise AttributeError(f"module 'meshseg' has no attribute '{name}'")


def register():
    """Blender entry point: import the bpy layer only now. Without the compiled module only
    the preferences, the panel and operators that say why are registered (blender.unavailable)."""
    from . import blender

    blender.register()


def unregister():
    from . import blender

    blender.unregister()
