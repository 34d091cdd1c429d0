"""One native mesh per (V, F) while a MeshHandle holds it (load, features, segment() share it)."""

import numpy as np
import pytest

import meshseg
from meshseg import _native
from meshseg.features import edge_features
from meshseg.segmentation import Segmenter
from shapes import waisted_tube


def write_tube_off(folder, segments, stations):
    """A waisted tube written as an OFF file (exact coordinates); its path."""
    V, F, _ = waisted_tube(segments=segments, stations=stations)
    path = folder / "tube.off"
    with open(path, "w") as out:
        out.write(f"OFF\n{len(V)} {len(F)} 0\n")
        np.savetxt(out, V, fmt="%.17g")
        np.savetxt(out, np.column_stack([np.full(len(F), 3), F]), fmt="%d")
    return path


def test_a_live_handle_is_shared_by_the_same_bytes_only():
    V, F, _ = waisted_tube(segments=16, stations=25)
    first = _native.MeshHandle(V, F)
    assert first.shares_mesh_with(_native.MeshHandle(V.copy(), F.copy()))
    moved = V.copy()
    moved[0, 0] += 1e-12
    assert not first.shares_mesh_with(_native.MeshHandle(moved, F))
    assert not first.shares_mesh_with(_native.MeshHandle(V, F[:, [1, 2, 0]].copy()))
    assert (first.edges() == _native.mesh_edges(V, F)).all()
    assert (first.num_vertices, first.num_edges, first.num_faces) == meshseg.validate_mesh(V, F)


def test_a_bad_mesh_raises_from_the_handle():
    V, F, _ = waisted_tube(segments=16, stations=25)
    with pytest.raises(ValueError, match="out of range"):
        _native.MeshHandle(V, np.where(F == 3, len(V) + 5, F).astype(np.int32))


def test_results_with_and_without_a_shared_mesh_are_identical(tmp_path):
    mesh = meshseg.load_mesh(write_tube_off(tmp_path, segments=24, stations=49))
    assert mesh.native is not None
    assert mesh.native.shares_mesh_with(_native.MeshHandle(mesh.V, mesh.F))
    shared = Segmenter(mesh.V, mesh.F).segment()
    shared_features = edge_features(mesh.V, mesh.F).features
    V2, F2 = mesh.V.copy(), mesh.F.copy()
    del mesh
    alone = Segmenter(V2, F2).segment()
    assert (shared.face_labels == alone.face_labels).all()
    assert (shared.vertex_labels == alone.vertex_labels).all()
    assert (edge_features(V2, F2).features == shared_features).all()


def test_a_loaded_mesh_pickles_and_copies_without_its_native_mesh(tmp_path):
    import copy
    import pickle

    mesh = meshseg.load_mesh(write_tube_off(tmp_path, segments=16, stations=25))
    for other in (pickle.loads(pickle.dumps(mesh)), copy.deepcopy(mesh), copy.copy(mesh)):
        assert other.native is None and (other.F == mesh.F).all()
        assert (other.V == mesh.V).all() and (other.face_source == mesh.face_source).all()
