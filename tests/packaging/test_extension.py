"""The Blender 4.2+ extension zip: its layout, and installed from disk into a fresh user
profile of bpy 4.2 LTS and 4.5 LTS (venvs from scripts/blender_envs.sh) it enables, loads the
wheel's module and libraries, segments a sample and uninstalls cleanly."""

import os
import tomllib
import zipfile

import pytest

from conftest import ROOT, SAMPLES, VENVS, run

CHECK = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scripts", "check_extension.py")


def test_extension_zip_layout(dist):
    archive = zipfile.ZipFile(dist["extension"])
    names = archive.namelist()
    assert all(n.startswith("meshseg/") for n in names)
    wheel = os.path.basename(dist["wheel"])
    assert f"meshseg/wheels/{wheel}" in names
    for required in ("meshseg/__init__.py", "meshseg/_native.py", "meshseg/blender/operators.py",
                     "meshseg/models/default_boundary_model.json"):
        assert required in names, required
    # One binary, in the wheel; no developer build, no caches.
    assert not any(n.endswith(".so") or ".so." in n or "__pycache__" in n for n in names)
    manifest = tomllib.loads(archive.read("meshseg/blender_manifest.toml").decode())
    assert manifest["wheels"] == [f"./wheels/{wheel}"]
    assert manifest["platforms"] == ["linux-x64"] and manifest["permissions"]["files"]
    with open(os.path.join(ROOT, "addon", "meshseg", "blender_manifest.toml"), "rb") as f:
        assert tomllib.load(f)["wheels"] == manifest["wheels"], "update the wheel name in blender_manifest.toml"


def test_legacy_zip_layout(dist):
    names = zipfile.ZipFile(dist["legacy"]).namelist()
    assert all(n.startswith("meshseg/") for n in names)
    assert "meshseg/blender_manifest.toml" not in names and "meshseg/_native.py" not in names
    assert any(n.startswith("meshseg/_native.cpython-311") and n.endswith(".so") for n in names)
    for library in ("libOpenMeshCore", "libembree3", "libtbb"):
        assert any(n.startswith("meshseg/libs/" + library) for n in names), library


@pytest.mark.parametrize("version", ["42", "45"])
def test_extension_installs_enables_and_segments_in_bpy(dist, version, tmp_path):
    python = os.path.join(VENVS, f"bpy{version}", "bin", "python")
    if not os.path.exists(python):
        pytest.skip(f"no {python}: run scripts/blender_envs.sh")
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"))
    out = run([python, CHECK, dist["extension"], os.path.join(SAMPLES, "static_teddy.blend"), "teddy"],
              env=env, cwd=str(tmp_path), timeout=600)
    assert f"EXTENSION_OK blender={version[0]}.{version[1]}" in out, out
