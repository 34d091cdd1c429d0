"""meshseg: learned mesh segmentation and kinematic skeletons from animated meshes.

The package works in plain Python 3 (``import meshseg`` needs numpy and the compiled module
``meshseg._native``, nothing from Blender) and is also the Blender add-on: Blender calls
``register()``, which is the only place the bpy code in ``meshseg.blender`` is imported.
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


def register():
    """Blender entry point: import the bpy layer only now."""
    from . import blender

    blender.register()


def unregister():
    from . import blender

    blender.unregister()
