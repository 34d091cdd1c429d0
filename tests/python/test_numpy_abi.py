"""The native module under a Python whose numpy it was not built for: a clear ImportError, never
a crash (pybind11 before 2.12, Debian 12's, cannot read numpy 2 arrays)."""

import os
import shutil
import subprocess
import sys

import pytest

ADDON = os.path.join(os.path.dirname(__file__), "..", "..", "addon")

TETRAHEDRON_EDGES = """
import numpy as np
from meshseg import _native
V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], np.int32)
print("edges", _native.mesh_edges(V, F).shape[0])
"""


def pythons_with_numpy_2():
    """Other CPython 3.11 interpreters on PATH whose numpy is 2 or later."""
    found = []
    for name in ("python3", "python3.11", "python"):
        path = shutil.which(name)
        if not path or os.path.realpath(path) == os.path.realpath(sys.executable):
            continue
        probe = subprocess.run(
            [path, "-c", "import sys, numpy; print(sys.version_info[:2] == (3, 11), numpy.__version__)"],
            capture_output=True, text=True)
        if probe.returncode == 0:
            same_minor, version = probe.stdout.split()
            if same_minor == "True" and int(version.split(".")[0]) >= 2 and path not in found:
                found.append(path)
    return found


def test_a_numpy_it_cannot_read_is_refused_not_crashed_on():
    others = pythons_with_numpy_2()
    if not others:
        pytest.skip("no other CPython 3.11 with numpy 2 on PATH")
    run = subprocess.run([others[0], "-c", TETRAHEDRON_EDGES], cwd=ADDON,
                         capture_output=True, text=True, timeout=120)
    assert run.returncode >= 0, f"the native module crashed (signal {-run.returncode})"
    if run.returncode == 0:  # built with a pybind11 that reads numpy 2
        assert run.stdout.split() == ["edges", "6"]
    else:
        assert "cannot read numpy 2 arrays" in run.stderr, run.stderr
