"""Learning the boundary-edge function: model files, label files, ground truth, the shipped
model, and the train / classify command line."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import meshseg
from meshseg import _native
from meshseg.learning import (carry_face_labels, derived_mesh_samples, edge_boundary_probability,
                              parse_ids, read_labels, subdivide_with_parents, train)
from meshseg.model import BoundaryModel, ModelFileError, load_model, save_model
from shapes import grid_box, waisted_tube

ADDON = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "addon")


def small_model(rounds=5):
    rng = np.random.default_rng(3)
    X = rng.normal(size=(400, 33))
    p = (X[:, 4] > 0.3).astype(float)
    trained = _native.train_adaboost(X, p, {"rounds": rounds})
    return BoundaryModel(trained["feature"], trained["threshold"], trained["polarity"],
                         trained["alpha"], meshseg.edge_feature_names(), {"data": "synthetic"}), X


def test_save_load_round_trip_gives_identical_H(tmp_path):
    model, X = small_model()
    assert model.feature[0] == 4
    path = tmp_path / "m.json"
    save_model(model, path)
    loaded = load_model(path)
    np.testing.assert_array_equal(loaded.evaluate(X), model.evaluate(X))
    assert loaded.training == {"data": "synthetic"}
    H = model.evaluate(X)
    assert H.min() >= -1.0 and H.max() <= 1.0
    assert np.mean((H > 0) == (X[:, 4] > 0.3)) == 1.0


def write_json(path, data):
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize("damage, message", [
    (lambda d: "{not json", "corrupt model file"),
    (lambda d: {**d, "format": "something-else"}, "not a meshseg boundary model"),
    (lambda d: {**d, "version": 99}, "model file version 99"),
    (lambda d: {**d, "feature_names": d["feature_names"][:-1]}, "it has 32 features, this meshseg computes 33"),
    (lambda d: {**d, "feature_names": ["x"] + d["feature_names"][1:]}, "feature 0 is 'x' there"),
    (lambda d: {**d, "stumps": []}, "model has no stumps"),
    (lambda d: {**d, "stumps": [{"feature": 1}] * d["rounds"]}, "malformed stump"),
    (lambda d: {**d, "rounds": d["rounds"] + 1}, "rounds but holds"),
    (lambda d: {**d, "stumps": [dict(s, polarity=3) for s in d["stumps"]]}, "malformed stump"),
    (lambda d: {**d, "stumps": [dict(s, feature=40) for s in d["stumps"]]}, "malformed stump"),
    (lambda d: {**d, "stumps": [dict(s, feature=2**32 + 4) for s in d["stumps"]]}, "not a 32-bit integer"),
    (lambda d: {**d, "stumps": [dict(s, feature=4.5) for s in d["stumps"]]}, "not a 32-bit integer"),
    (lambda d: {**d, "stumps": [dict(s, feature=float("inf")) for s in d["stumps"]]}, "malformed stump"),
    (lambda d: {**d, "training": [1, 2]}, "training. must be an object"),
    (lambda d: {**d, "training": {"feature_options": 3}}, "feature_options. must be an object"),
])
def test_bad_model_files(tmp_path, damage, message):
    model, _ = small_model()
    data = damage(model.to_json())
    path = tmp_path / "bad.json"
    if isinstance(data, str):
        path.write_text(data)
    else:
        write_json(path, data)
    with pytest.raises(ModelFileError, match=message):
        load_model(path)
    with pytest.raises(ModelFileError, match="no such model file"):
        load_model(tmp_path / "missing.json")


def test_a_model_is_only_applied_to_the_features_it_was_trained_on(tmp_path):
    model, X = small_model()
    defaults = meshseg.feature_option_defaults()
    assert load_model().feature_options == defaults  # the shipped model records the defaults
    assert model.feature_options == defaults  # a model that records nothing: the defaults
    other = dict(model.to_json())
    other["training"] = {"feature_options": dict(defaults, sdf_num_rays=60),
                         "feature_version": _native.FEATURE_VERSION}
    path = write_json(tmp_path / "rays60.json", other)
    with pytest.raises(ModelFileError, match="other feature parameters .sdf_num_rays 60 there, 30 here"):
        load_model(path)
    loaded = load_model(path, feature_options={"sdf_num_rays": 60})  # an experiment's own features
    assert loaded.feature_options["sdf_num_rays"] == 60
    with pytest.raises(ModelFileError, match="sdf_num_rays 60 there, 45 here"):
        load_model(path, feature_options={"sdf_num_rays": 45})
    other["training"] = {"feature_version": _native.FEATURE_VERSION + 1}
    with pytest.raises(ModelFileError, match="features of version"):
        load_model(write_json(tmp_path / "v.json", other))
    other["training"] = {"feature_options": {"rays": 3}}
    with pytest.raises(ModelFileError, match="unknown feature option.s. rays"):
        load_model(write_json(tmp_path / "u.json", other))


def test_label_files(tmp_path):
    good = tmp_path / "a.seg"
    good.write_text("0\n1\n1\n2\n")
    np.testing.assert_array_equal(read_labels(good, 4), [0, 1, 1, 2])
    with pytest.raises(ValueError, match="4 labels, but the mesh has 5"):
        read_labels(good, 5)
    bad = tmp_path / "b.seg"
    bad.write_text("0\n1\nx\n2\n")
    with pytest.raises(ValueError, match="line 3"):
        read_labels(bad)
    with pytest.raises(ValueError):
        read_labels(tmp_path / "missing.seg")


def test_edge_boundary_probability_on_a_box():
    V, F = grid_box(n=2)
    centres = V[F].mean(axis=1)
    top = (centres[:, 2] > 0.49).astype(np.int32)      # top side vs the rest
    side = (centres[:, 0] > 0.49).astype(np.int32)     # +x side vs the rest
    p = edge_boundary_probability(V, F, [top, top])
    edges = meshseg.mesh_edges(V, F)
    mid = V[edges].mean(axis=1)
    on_top_rim = np.isclose(mid[:, 2], 0.5) & (np.isclose(np.abs(mid[:, 0]), 0.5) | np.isclose(np.abs(mid[:, 1]), 0.5))
    np.testing.assert_array_equal(p, on_top_rim.astype(float))
    p2 = edge_boundary_probability(V, F, [top, side])
    shared = on_top_rim & np.isclose(mid[:, 0], 0.5)
    assert np.all(p2[shared] == 1.0)
    assert np.all(p2[on_top_rim & ~shared] == 0.5)
    with pytest.raises(ValueError):
        edge_boundary_probability(V, F, [top[:-1]])


def test_carry_face_labels():
    labels = np.array([5, 7, 9])
    np.testing.assert_array_equal(carry_face_labels(labels, [2, 0, 0, 1]), [9, 5, 5, 7])
    assert carry_face_labels(labels, np.array([1])).dtype == np.int32
    with pytest.raises(ValueError, match="parent face index 3 outside the source mesh's 3 faces"):
        carry_face_labels(labels, [0, 3])
    with pytest.raises(ValueError, match="parent face index -1"):
        carry_face_labels(labels, [-1, 0])
    with pytest.raises(ValueError, match="face indices"):
        carry_face_labels(labels, [0.5])


def test_subdivide_with_parents_puts_every_child_inside_its_parent():
    V, F = grid_box(n=2)
    V2, F2, parent = subdivide_with_parents(V, F)
    assert F2.shape == (4 * len(F), 3) and len(V2) == len(V) + len(meshseg.mesh_edges(V, F))
    # every child's centroid is a convex combination of its parent's corners, and a child is a
    # quarter of its parent with the same normal (orientation kept)
    def normals(V, F):
        return np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    n, n2 = normals(V, F), normals(V2, F2)
    np.testing.assert_allclose(n2 * 4, n[parent], atol=1e-12)
    c2 = V2[F2].mean(axis=1)
    A = V[F[parent]]  # corners of the parent
    for i in range(len(F2)):
        M = np.vstack([A[i].T, np.ones(3)])
        bary = np.linalg.solve(M.T @ M, M.T @ np.r_[c2[i], 1.0])
        assert np.all(bary > 0.1), (i, bary)
    # still closed: every edge in exactly two faces
    e = np.sort(np.concatenate([F2[:, [0, 1]], F2[:, [1, 2]], F2[:, [2, 0]]]), axis=1)
    assert np.all(np.unique(e, axis=0, return_counts=True)[1] == 2)


def test_derived_mesh_samples_carry_the_boundaries_to_the_subdivision():
    V, F = grid_box(n=2)
    top = (V[F].mean(axis=1)[:, 2] > 0.49).astype(np.int32)
    side = (V[F].mean(axis=1)[:, 0] > 0.49).astype(np.int32)
    p = edge_boundary_probability(V, F, [top, side])
    V2, F2, parent = subdivide_with_parents(V, F)
    X, p2 = derived_mesh_samples(V2, F2, parent, [top, side])
    assert X.shape == (len(p2), 33)
    np.testing.assert_array_equal(X, meshseg.edge_features(V2, F2).features)
    # each boundary edge is cut in two halves with its probability; edges inside a parent face
    # separate nothing
    E2 = meshseg.mesh_edges(V2, F2)
    interior = (E2 >= len(V)).all(axis=1)
    assert np.all(p2[interior] == 0)
    assert p2.sum() == pytest.approx(2 * p.sum())
    assert sorted(p2[p2 > 0]) == sorted(np.repeat(p[p > 0], 2))
    # a seeded subset of the rows
    row_ids = np.repeat(np.arange(len(p2), dtype=float)[:, None], 33, axis=1)  # row i holds i
    Xs, ps = derived_mesh_samples(V2, F2, parent, [top, side], max_rows=20, seed=1, X=row_ids)
    assert Xs.shape == (20, 33) and len(ps) == 20
    Xt, _ = derived_mesh_samples(V2, F2, parent, [top, side], max_rows=20, seed=1, X=row_ids)
    np.testing.assert_array_equal(Xs, Xt)
    rows = Xs[:, 0].astype(int)
    assert len(np.unique(rows)) == 20
    np.testing.assert_array_equal(ps, p2[rows])
    with pytest.raises(ValueError, match="parents for"):
        derived_mesh_samples(V2, F2, parent[:-1], [top])
    with pytest.raises(ValueError, match="feature rows"):
        derived_mesh_samples(V2, F2, parent, [top], X=X[:-1])


def test_parse_ids():
    assert parse_ids("1-3,7, 21-22") == [1, 2, 3, 7, 21, 22]


def test_shipped_model_finds_a_concave_crease():
    V, F, waist = waisted_tube()
    result = meshseg.edge_features(V, F)
    H = load_model().evaluate(result.features)
    edges = result.edges
    on_crease = np.isin(edges, waist).all(axis=1)
    assert on_crease.sum() == 48
    # The crease ring is a boundary, and most of the rest is not.
    assert np.mean(H[on_crease] > 0) > 0.9
    far = np.abs(V[edges].mean(axis=1)[:, 2]) > 0.6
    assert np.mean(H[far] < 0) > 0.8


def test_train_and_classify_command_line(shared_data, tmp_path):
    data = os.path.join(shared_data, "princeton-seg")
    cache = tmp_path / "cache"
    env = dict(os.environ, PYTHONPATH=ADDON)
    out = tmp_path / "model.json"
    run = subprocess.run([sys.executable, "-m", "meshseg", "train", "--data", data, "--ids", "1,21",
                          "--rounds", "20", "--cache", str(cache), "--quiet", "-o", str(out)],
                         env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "trained 20 stumps on 2 meshes" in run.stdout
    model = load_model(out)
    assert model.training["num_meshes"] == 2 and model.training["ids"] == [1, 21]
    # A second run reads the features from the cache.
    again = train(data, ids=[1, 21], rounds=20, cache_dir=str(cache), progress=False)
    np.testing.assert_array_equal(again.threshold, model.threshold)
    assert len(list(cache.iterdir())) == 2
    H_path = tmp_path / "h.txt"
    run = subprocess.run([sys.executable, "-m", "meshseg", "classify", os.path.join(data, "off", "2.off"),
                          "--model", str(out), "-o", str(H_path)], env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    rows = np.loadtxt(H_path)
    mesh = meshseg.load_mesh(os.path.join(data, "off", "2.off"))
    assert rows.shape == (len(meshseg.mesh_edges(mesh.V, mesh.F)), 3)
    bad = subprocess.run([sys.executable, "-m", "meshseg", "classify", os.path.join(data, "off", "2.off"),
                          "--model", str(tmp_path / "nope.json"), "-o", str(H_path)], env=env,
                         capture_output=True, text=True)
    assert bad.returncode == 1 and "no such model file" in bad.stderr


def test_cache_key_of_the_thesis_features_is_unchanged_by_the_surface_options(tmp_path):
    """The surface-unit options at 0 (the thesis features) do not enter the cache key, so
    caches made before they existed stay valid; a radius does."""
    from meshseg.learning import _cache_key
    path = tmp_path / "m.off"
    path.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    defaults = meshseg.feature_option_defaults()
    old = {k: v for k, v in defaults.items() if k not in ("edge_radius", "curvature_smoothing_radius")}
    assert _cache_key(str(path), defaults) == _cache_key(str(path), old)
    assert _cache_key(str(path), dict(defaults, edge_radius=0.01)) != _cache_key(str(path), old)
