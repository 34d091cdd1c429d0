"""The 33 edge features through the Python package (SPEC 2)."""

import threading
import time

import numpy as np
import pytest

import meshseg
from meshseg import _native
from shapes import grid_box, icosphere, rotation


def test_names_and_order():
    names = meshseg.edge_feature_names()
    assert len(names) == 33 and len(set(names)) == 33
    criteria = meshseg.criterion_names()
    assert criteria == ["k1", "k2", "gaussian", "mean", "shape_index", "curvedness",
                        "global_curvature", "shape_diameter"]
    assert names[0] == "k1_side_sum" and names[1] == "k1_side_absdiff"
    assert names[16] == "k1_ring_sum" and names[-1] == "dihedral_angle"


def test_option_defaults_come_from_cpp():
    defaults = meshseg.feature_option_defaults()
    assert defaults["sdf_num_rays"] == 30
    assert defaults["sdf_cone_angle_degrees"] == 120.0
    assert defaults["sdf_normalization_alpha"] == 4.0
    assert defaults["global_radius_fraction"] == pytest.approx(0.10)
    assert set(defaults) == set(_native.feature_option_help())


def test_every_feature_parameter_has_one_line_of_help_with_its_default():
    helps = meshseg.feature_option_help()
    assert list(helps) == list(meshseg.feature_option_defaults())
    for name, text in helps.items():
        assert "\n" not in text and "default " in text, name
    assert "default 30" in helps["sdf_num_rays"] and "degrees" in helps["sdf_cone_angle_degrees"]


def test_unknown_or_bad_option():
    V, F = icosphere(1.0, 2)
    with pytest.raises(ValueError, match="unknown feature option 'rays'"):
        meshseg.edge_features(V, F, rays=10)
    with pytest.raises(ValueError, match="'sdf_num_rays' has the wrong type"):
        meshseg.edge_features(V, F, sdf_num_rays="many")
    with pytest.raises(ValueError):
        meshseg.edge_features(V, F, sdf_num_rays=0)


def test_shapes_dtypes_and_unpacking():
    V, F = icosphere(1.0, 3)
    result = meshseg.edge_features(V, F)
    E, X, names, C = result
    assert E.shape == (len(meshseg.mesh_edges(V, F)), 2) and E.dtype == np.int32
    assert np.all(E[:, 0] < E[:, 1])
    assert X.shape == (len(E), 33) and X.dtype == np.float64
    assert C.shape == (len(V), 8)
    assert np.all(np.isfinite(X)) and np.all(np.isfinite(C))
    assert set(result.seconds) == {"curvature", "global_curvature", "shape_diameter", "edge_assembly"}


def test_sphere_curvature_in_input_units():
    radius = 3.0
    V, F = icosphere(radius, 4)
    C = meshseg.edge_features(V, F).vertex_criteria
    diagonal = np.linalg.norm(V.max(0) - V.min(0))
    for column in (0, 1):
        k = C[:, column] / diagonal
        assert np.max(np.abs(k * radius - 1.0)) < 0.05
    # A sphere is an umbilic convex surface: shape index 1 everywhere.
    assert np.min(C[:, 4]) > 0.95


def test_cube_edges_are_convex_right_angles():
    V, F = grid_box(n=4)
    result = meshseg.edge_features(V, F)
    angle = np.degrees(result.features[:, -1])
    # Edges on the cube's 12 sharp edges: their midpoints lie on two sides of the box.
    midpoints = V[result.edges].mean(axis=1)
    on_edge = np.sum(np.isclose(np.abs(midpoints), 0.5), axis=1) >= 2
    assert on_edge.sum() == 12 * 4
    np.testing.assert_allclose(angle[on_edge], 90.0, atol=1e-9)
    np.testing.assert_allclose(angle[~on_edge], 0.0, atol=1e-6)


def test_invariant_to_scale_and_rigid_motion():
    V, F = grid_box(size=(1.0, 0.6, 0.4), n=6)
    base = meshseg.edge_features(V, F).features
    R = rotation([1.0, 2.0, 0.5], 0.7)
    moved = meshseg.edge_features(10.0 * V @ R.T + np.array([3.0, -7.0, 2.0]), F).features
    scale = np.maximum(np.abs(base), 1e-3 * np.abs(base).max(axis=0))
    relative = np.max(np.abs(moved - base) / scale, axis=0)
    names = meshseg.edge_feature_names()
    sdf = np.array(["shape_diameter" in n for n in names])
    # Double precision everywhere but in Embree's single-precision rays: 1e-6 relative for the
    # curvature and angle features, 1e-4 for the shape diameter ones.
    assert relative[~sdf].max() < 1e-6, dict(zip(np.array(names)[~sdf], relative[~sdf]))
    assert relative[sdf].max() < 1e-4, dict(zip(np.array(names)[sdf], relative[sdf]))


def test_open_and_two_component_meshes_are_finite():
    V, F = icosphere(1.0, 3)
    keep = V[F].mean(axis=1)[:, 2] < 0.6  # cut a hole at the top
    open_F = F[keep]
    result = meshseg.edge_features(V, open_F)
    assert np.all(np.isfinite(result.features))
    V2 = np.vstack([V, V * 0.5 + [4.0, 0.0, 0.0]])
    F2 = np.vstack([F, F + len(V)])
    result = meshseg.edge_features(V2, F2)
    assert np.all(np.isfinite(result.features))
    # Each sphere is uniform: the big one has the smaller normalised curvature.
    k1 = result.vertex_criteria[:, 0]
    assert k1[: len(V)].mean() < k1[len(V):].mean()


def test_native_call_releases_the_gil():
    V, F = icosphere(1.0, 5)  # ~10k vertices: long enough to observe
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.002)

    thread = threading.Thread(target=ticker)
    thread.start()
    start = time.perf_counter()
    meshseg.edge_features(V, F)
    end = time.perf_counter()
    stop.set()
    thread.join()
    during = [t for t in ticks if start < t < end]
    # With the GIL held, the ticker could not run at all during the call.
    assert len(during) >= 0.25 * (end - start) / 0.002 or len(during) >= 10


def test_error_message_is_intact():
    V, F = icosphere(1.0, 1)
    F = F.copy()
    F[5] = [0, 0, 1]
    with pytest.raises(ValueError) as info:
        meshseg.edge_features(V, F)
    assert str(info.value) == "face 5 (0, 0, 1) repeats a vertex index"


def test_surface_unit_options():
    """edge_radius and curvature_smoothing_radius (features in surface units): default 0 is the
    thesis features exactly; a radius keeps the dihedral angle column at any resolution."""
    defaults = meshseg.feature_option_defaults()
    assert defaults["edge_radius"] == 0.0 and defaults["curvature_smoothing_radius"] == 0.0
    V, F = icosphere(1.0, 2)
    thesis = meshseg.edge_features(V, F).features
    same = meshseg.edge_features(V, F, edge_radius=0.0, curvature_smoothing_radius=0.0).features
    assert np.array_equal(thesis, same)
    surface = {"edge_radius": 0.05, "curvature_smoothing_radius": 0.05}
    coarse = meshseg.edge_features(V, F, **surface).features[:, -1].mean()
    fine = meshseg.edge_features(*icosphere(1.0, 4), **surface).features[:, -1].mean()
    assert fine / coarse == pytest.approx(1.0, abs=0.15)
    assert thesis[:, -1].mean() / meshseg.edge_features(*icosphere(1.0, 4)).features[:, -1].mean() > 3
    for name in surface:
        with pytest.raises(ValueError, match=name.split("_")[-1]):
            meshseg.edge_features(V, F, **{name: -0.01})
