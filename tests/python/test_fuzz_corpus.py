"""The committed fuzz seed corpus (fuzz/corpus/<target>/) replayed through the Python readers
with the atheris targets' own checks (fuzz/fuzz_<target>.py), without atheris: only the
documented ValueError / OSError / MeshsegError may come out. The C++ targets' corpora are
replayed by tests/native/test_fuzz_corpus.cpp; here the mesh readers see them through
meshseg.load_mesh too."""

import importlib
import os
import sys

import pytest

import meshseg

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FUZZ = os.path.join(ROOT, "fuzz")
CORPUS = os.path.join(FUZZ, "corpus")
PY_TARGETS = ["pc2", "mdd", "obj_frames", "model", "vertex_labels"]


def seeds(target):
    folder = os.path.join(CORPUS, target)
    return [os.path.join(folder, n) for n in sorted(os.listdir(folder))]


def read(path):
    with open(path, "rb") as f:
        return f.read()


@pytest.fixture(scope="module")
def pyfuzz():
    sys.path.insert(0, FUZZ)
    try:
        yield importlib.import_module("pyfuzz")
    finally:
        sys.path.remove(FUZZ)


@pytest.mark.parametrize("target", PY_TARGETS)
def test_python_reader_seeds_give_only_documented_errors(pyfuzz, target):
    check = importlib.import_module(f"fuzz_{target}").check
    paths = seeds(target)
    assert paths
    for path in paths:
        pyfuzz.run_one(check, read(path))


@pytest.mark.parametrize("target", ["off", "obj", "ply"])
def test_mesh_reader_seeds_load_or_give_value_error(tmp_path, target):
    for path in seeds(target):
        copy = tmp_path / f"seed.{target}"
        copy.write_bytes(read(path))
        try:
            mesh = meshseg.load_mesh(copy)
        except ValueError:
            continue
        assert mesh.F.shape[1] == 3 and len(mesh.face_source) == len(mesh.F)
