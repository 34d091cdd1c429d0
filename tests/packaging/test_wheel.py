"""The self-contained wheel: its tag and contents, installed into a fresh venv its module finds
OpenMesh, Embree and TBB inside the wheel, and the CLI segments a mesh with the system's copies
of those libraries hidden. And `pip install .` from the checkout."""

import glob
import os
import re
import subprocess
import zipfile

import pytest

from conftest import ROOT, SAMPLES, make_venv, run

LIBRARIES = ("libOpenMeshCore", "libembree3", "libtbb")
SUBCOMMANDS = ("train", "classify", "segment", "evaluate", "skeleton")


def test_wheel_name_and_contents(dist):
    name = os.path.basename(dist["wheel"])
    assert re.fullmatch(r"meshseg-0\.1\.0-cp311-cp311-manylinux_2_\d+_x86_64\.whl", name), name
    names = zipfile.ZipFile(dist["wheel"]).namelist()
    assert "meshseg/__init__.py" in names and "meshseg/models/default_boundary_model.json" in names
    assert "meshseg/blender/operators.py" in names
    assert any(re.fullmatch(r"meshseg/_native\.cpython-311-x86_64-linux-gnu\.so", n) for n in names)
    for library in LIBRARIES:
        assert any(n.startswith("meshseg.libs/" + library) for n in names), (library, names)
    assert not any("__pycache__" in n or n.endswith((".pyc", ".toml")) for n in names)
    entry_points = next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
    assert "meshseg = meshseg.__main__:main" in zipfile.ZipFile(dist["wheel"]).read(entry_points).decode()


@pytest.fixture(scope="module")
def installed(dist, tmp_path_factory):
    """(venv python, module path) of the wheel installed with numpy from PyPI."""
    venv = tmp_path_factory.mktemp("wheel-venv")
    python = make_venv(venv, dist["wheel"])
    module = run([python, "-c", "import meshseg._native as n; print(n.__file__)"]).strip()
    return python, module


def test_the_module_resolves_its_libraries_inside_the_wheel(installed):
    python, module = installed
    site_packages = os.path.dirname(os.path.dirname(module))
    ldd = run(["ldd", module])
    assert "not found" not in ldd, ldd
    resolved = {line.split()[0]: os.path.normpath(line.split("=> ")[1].split(" (")[0])
                for line in ldd.splitlines() if "=> " in line}
    for library in LIBRARIES:
        names = [name for name in resolved if name.startswith(library)]
        assert names, ldd
        for name in names:
            assert os.path.dirname(resolved[name]) == os.path.join(site_packages, "meshseg.libs"), ldd


def test_console_command_has_the_cli_subcommands(installed):
    python, _ = installed
    help_text = run([os.path.join(os.path.dirname(python), "meshseg"), "--help"])
    for command in SUBCOMMANDS:
        assert command in help_text, help_text


def system_copies():
    """The system's files of OpenMesh, Embree and TBB (what the developer build links to)."""
    found = set()
    for library in LIBRARIES:
        for path in glob.glob(f"/usr/lib/*/{library}*.so*") + glob.glob(f"/usr/local/lib/{library}*.so*"):
            found.add(os.path.realpath(path))
    return sorted(found)


def test_cli_segments_with_the_system_libraries_hidden(installed, tmp_path):
    """In a private mount namespace, /dev/null is bound over every system copy of the three
    libraries; the wheel's CLI still segments blend_samples/arm.off."""
    python, _ = installed
    hidden = system_copies()
    if not hidden:
        pytest.skip("no system copy of the libraries to hide: nothing to show")
    probe = subprocess.run(["unshare", "-m", "true"], capture_output=True)
    if probe.returncode != 0:
        pytest.skip(f"unshare -m is not permitted here: {probe.stderr.decode().strip()}")
    out = tmp_path / "arm.seg"
    mounts = "".join(f"mount --bind /dev/null {p} && " for p in hidden)
    # First prove the hiding works: loading a system copy must now fail.
    shell = (f"{mounts}"
             f"! {python} -c 'import ctypes; ctypes.CDLL(\"{hidden[0]}\")' 2>/dev/null && "
             f"{os.path.dirname(python)}/meshseg segment {SAMPLES}/arm.off --threshold 0 -o {out}")
    stdout = run(["unshare", "-m", "sh", "-c", shell], cwd=str(tmp_path))
    faces = int(open(os.path.join(SAMPLES, "arm.off")).read().split()[2])
    labels = out.read_text().split()
    assert len(labels) == faces and len(set(labels)) >= 2, (stdout, len(labels), set(labels))


def test_pip_install_from_the_checkout(tmp_path):
    """`pip install .` (scikit-build-core over CMakeLists.txt) into a fresh venv: the package,
    its compiled module inside the venv and the shipped model."""
    python = make_venv(tmp_path / "venv", ROOT)
    out = run([python, "-c", "import os, meshseg, meshseg._native as n, meshseg.model as m; "
                             "print(n.__file__); print(os.path.dirname(meshseg.__file__))"])
    module, package = out.split()
    assert module.startswith(str(tmp_path / "venv")) and package.startswith(str(tmp_path / "venv"))
    assert os.path.isfile(os.path.join(package, "models", "default_boundary_model.json"))
    assert "segment" in run([str(tmp_path / "venv" / "bin" / "meshseg"), "segment", "--help"])
