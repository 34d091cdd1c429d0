"""Packaging tests (plain python3 -m pytest tests/packaging): the wheel, the source install,
the extension in bpy 4.2 and 4.5. They build dist/ once per session into a temporary directory
(scripts/package_addon.sh; the compiled objects are kept in build/wheel-TAG/)."""

import os
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SAMPLES = os.path.join(ROOT, "blend_samples")
VENVS = os.environ.get("MESHSEG_VENVS", "/work/venvs")


def python311():
    """A CPython 3.11 to make venvs with (the wheel is cp311): WHEEL_PYTHON, python3.11, python3."""
    for candidate in (os.environ.get("WHEEL_PYTHON"), shutil.which("python3.11"), shutil.which("python3"),
                      sys.executable):
        if candidate and subprocess.run(
                [candidate, "-c", "import sys; sys.exit(sys.version_info[:2] != (3, 11))"]).returncode == 0:
            return candidate
    pytest.fail("no CPython 3.11 found (set WHEEL_PYTHON)")


def run(args, timeout=900, **kwargs):
    """Run a command; fail the test with its output when it fails. Returns stdout."""
    done = subprocess.run(args, capture_output=True, text=True, timeout=timeout, **kwargs)
    assert done.returncode == 0, f"{args}\n{done.stdout[-4000:]}\n{done.stderr[-4000:]}"
    return done.stdout


@pytest.fixture(scope="session")
def dist(tmp_path_factory):
    """{'wheel', 'extension', 'legacy'}: the paths scripts/package_addon.sh wrote."""
    out = tmp_path_factory.mktemp("dist")
    run([os.path.join(ROOT, "scripts", "package_addon.sh"), str(out)], timeout=1800)
    (wheel,) = out.glob("meshseg-*.whl")
    (extension,) = out.glob("meshseg-*-linux_x64.zip")
    (legacy,) = out.glob("meshseg-*-legacy.zip")
    return {"wheel": str(wheel), "extension": str(extension), "legacy": str(legacy)}


def make_venv(path, *install):
    """A fresh venv of CPython 3.11 with `install` (pip arguments) installed; its python."""
    run([python311(), "-m", "venv", str(path)])
    python = os.path.join(str(path), "bin", "python")
    env = dict(os.environ, CMAKE_BUILD_PARALLEL_LEVEL=str(os.cpu_count() or 1))
    run([python, "-m", "pip", "install", "-q", *install], timeout=1800, env=env)
    return python
