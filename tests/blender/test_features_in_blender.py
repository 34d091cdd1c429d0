"""meshseg inside Blender: the package imports without pulling in bpy code, and computes the
edge features of a Blender mesh."""

import importlib
import sys

import bpy
import numpy as np
import pytest

from addon_helpers import ADDON_MODULE


def triangles_of(mesh):
    """Vertex positions and triangles of a Blender mesh (loop triangles), as numpy arrays."""
    mesh.calc_loop_triangles()
    V = np.empty(len(mesh.vertices) * 3, dtype=np.float64)
    mesh.vertices.foreach_get("co", V)
    F = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", F)
    return V.reshape(-1, 3), F.reshape(-1, 3)


def test_import_does_not_load_bpy_layer():
    for name in [m for m in sys.modules if m == ADDON_MODULE or m.startswith(ADDON_MODULE + ".")]:
        del sys.modules[name]
    meshseg = importlib.import_module(ADDON_MODULE)

    assert ADDON_MODULE + ".blender" not in sys.modules
    assert meshseg._native.NUM_EDGE_FEATURES == 33


def test_features_of_a_blender_sphere():
    meshseg = importlib.import_module(ADDON_MODULE)

    bpy.ops.wm.read_factory_settings(use_empty=True)
    radius = 2.0
    bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=radius)
    V, F = triangles_of(bpy.context.active_object.data)
    result = meshseg.edge_features(V, F)
    assert result.features.shape == (len(meshseg.mesh_edges(V, F)), 33)
    assert np.all(np.isfinite(result.features))
    # Curvatures are of the unit-diagonal mesh: input units are k / diagonal.
    diagonal = np.linalg.norm(V.max(0) - V.min(0))
    k1 = result.vertex_criteria[:, 0] / diagonal
    k2 = result.vertex_criteria[:, 1] / diagonal
    # The UV sphere's poles are fans of thin triangles: judge the bulk of the vertices.
    assert np.median(np.abs(k1 * radius - 1.0)) < 0.05
    assert np.median(np.abs(k2 * radius - 1.0)) < 0.05


def test_bad_blender_mesh_gives_value_error():
    meshseg = importlib.import_module(ADDON_MODULE)

    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.mesh.primitive_plane_add()
    V, F = triangles_of(bpy.context.active_object.data)
    F[0, 1] = F[0, 0]
    with pytest.raises(ValueError, match="repeats a vertex index"):
        meshseg.edge_features(V, F)
