"""Mesh input through the Python package: arrays, files, and every bad input's error."""

import numpy as np
import pytest

import meshseg
from shapes import grid_box, icosphere


def tetrahedron():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int32)
    return V, F


def test_validate_counts():
    V, F = tetrahedron()
    assert meshseg.validate_mesh(V, F) == (4, 6, 4)
    V, F = grid_box(n=4)
    nv, ne, nf = meshseg.validate_mesh(V, F)
    assert nv - ne + nf == 2  # closed genus-0 surface


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda V, F: (V, F.astype(np.float64)), "F must be an integer array"),
        (lambda V, F: (V.astype(np.complex128), F), "V must be a real numeric array"),
        (lambda V, F: (V[:, :2], F), r"V must have shape \(#V, 3\), got \(4, 2\)"),
        (lambda V, F: (V, np.hstack([F, F[:, :1]])), r"F must have shape \(#F, 3\)"),
        (lambda V, F: (V.ravel(), F), "V must have shape"),
        (lambda V, F: (np.zeros((0, 3)), np.zeros((0, 3), np.int32)), "empty mesh"),
        (lambda V, F: (V, np.zeros((0, 3), np.int32)), "F has no faces"),
        (lambda V, F: (V, np.where(F == 3, 9, F)), "vertex index 9 out of range"),
        (lambda V, F: (V, np.where(F == 3, -2, F)), "vertex index -2 out of range"),
        (lambda V, F: (V, np.vstack([F[:3], [[1, 1, 2]]])), "repeats a vertex index"),
        (lambda V, F: (np.where(V == 1, np.nan, V), F), "non-finite coordinate"),
        (lambda V, F: (np.where(V == 1, np.inf, V), F), "non-finite coordinate"),
        (lambda V, F: (V, np.vstack([F, [[0, 2, 1]]])), "cannot be added"),
        (lambda V, F: (V, F.astype(np.int64) + 2**33), "do not fit in int32"),
    ],
)
def test_bad_input_raises_value_error(change, message):
    V, F = change(*tetrahedron())
    with pytest.raises(ValueError, match=message):
        meshseg.validate_mesh(V, F)
    with pytest.raises(ValueError, match=message):
        meshseg.edge_features(V, F)


def test_non_manifold_edge_is_refused():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]], np.int32)
    with pytest.raises(ValueError, match=r"face 2 \(0, 1, 4\) cannot be added"):
        meshseg.validate_mesh(V, F)


def test_other_dtypes_are_converted():
    V, F = tetrahedron()
    assert meshseg.validate_mesh(V.astype(np.float32), F.astype(np.int64)) == (4, 6, 4)
    assert meshseg.validate_mesh(V.tolist(), F.tolist()) == (4, 6, 4)
    # Non-contiguous views are fine too.
    V2 = np.asfortranarray(V)
    assert meshseg.validate_mesh(V2, F[:, [0, 1, 2]]) == (4, 6, 4)


def write_off(path, V, F):
    with open(path, "w") as out:
        out.write(f"OFF\n{len(V)} {len(F)} 0\n")
        for v in V:
            out.write(" ".join(map(repr, v)) + "\n")
        for f in F:
            out.write("3 " + " ".join(map(str, f)) + "\n")


def test_load_mesh_round_trip(tmp_path):
    V, F = icosphere(1.5, 2)
    path = tmp_path / "sphere.off"
    write_off(path, V, F)
    mesh = meshseg.load_mesh(path)
    np.testing.assert_array_equal(mesh.F, F)
    np.testing.assert_allclose(mesh.V, V, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(mesh.face_source, np.arange(len(F)))
    assert mesh.V.dtype == np.float64 and mesh.F.dtype == np.int32


def test_load_obj_quads(tmp_path):
    path = tmp_path / "quads.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
                    "f 1 2 3 4\nf 2 5 6 3\n")
    mesh = meshseg.load_mesh(path)
    assert mesh.F.shape == (4, 3)
    np.testing.assert_array_equal(mesh.face_source, [0, 0, 1, 1])


def test_load_errors(tmp_path):
    with pytest.raises(ValueError, match="cannot open"):
        meshseg.load_mesh(tmp_path / "nothing.off")
    bad = tmp_path / "bad.off"
    bad.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 1\n")
    with pytest.raises(ValueError, match="repeats a vertex index"):
        meshseg.load_mesh(bad)
    with pytest.raises(ValueError, match="unknown mesh format"):
        meshseg.load_mesh(tmp_path / "mesh.xyz")


def test_princeton_mesh_loads(shared_data):
    mesh = meshseg.load_mesh(f"{shared_data}/princeton-seg/off/284.off")
    assert mesh.num_vertices > 25000
    nv, ne, nf = meshseg.validate_mesh(mesh.V, mesh.F)
    assert nv - ne + nf == 2
