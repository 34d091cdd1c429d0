"""The installable add-on: versions agree, the legacy zip (Blender 3.4 to 4.1 with Python 3.11)
has the package folder at its root with the self-contained compiled module and the model; the
zip of this Blender (4.2+: the extension, installed from disk; older: the legacy zip) installs
and enables from a temporary user directory, runs, and disabling leaves no trace. Headless
command lines from the docs work. (The extension's layout and uninstall: tests/packaging.)"""

import ast
import os
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import bpy
import numpy as np
import pytest

from addon_helpers import ADDON_MODULE, ROOT, SAMPLES, blender_command

PACKAGE = os.path.join(ROOT, "addon", "meshseg")
CHECK_INSTALLED = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scripts",
                               "check_installed_addon.py")


def bl_info():
    tree = ast.parse(open(os.path.join(PACKAGE, "__init__.py")).read())
    node = next(n.value for n in tree.body if isinstance(n, ast.Assign) and n.targets[0].id == "bl_info")
    return ast.literal_eval(node)


def run_blender(args, env=None, timeout=300):
    """Another Blender, headless; returns its stdout, failing the test with its output."""
    run = subprocess.run(blender_command(*args), capture_output=True, text=True,
                         env=env, timeout=timeout)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    return run.stdout


def temporary_user_env(tmp_path):
    env = dict(os.environ)
    env["BLENDER_USER_RESOURCES"] = str(tmp_path / "resources")  # 4.2+: extensions go there
    env["BLENDER_USER_SCRIPTS"] = str(tmp_path / "scripts")
    env["BLENDER_USER_CONFIG"] = str(tmp_path / "config")
    return env


def test_versions_and_manifest_agree():
    info = bl_info()
    # The oldest Blender each is tested in: Debian 12's 3.4 (legacy zip), bpy 4.2 (extension).
    assert info["blender"] == (3, 4, 0)
    import meshseg

    with open(os.path.join(PACKAGE, "blender_manifest.toml"), "rb") as f:
        manifest = tomllib.load(f)
    version = ".".join(map(str, info["version"]))
    assert manifest["version"] == version == meshseg.__version__
    for key in ("schema_version", "id", "name", "tagline", "maintainer", "type",
                "blender_version_min", "license"):
        assert manifest[key], key
    assert manifest["id"] == "meshseg" and manifest["type"] == "add-on"
    assert manifest["blender_version_min"] == "4.2.0"
    assert manifest["platforms"] == ["linux-x64"] and manifest["permissions"]["files"]
    assert len(manifest["wheels"]) == 1 and manifest["wheels"][0].startswith(f"./wheels/meshseg-{version}-cp311-")
    # The extension platform refuses a tagline over 64 characters or ending in punctuation.
    assert not manifest["tagline"].endswith(".") and len(manifest["tagline"]) <= 64


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    """{"legacy": zip, "extension": zip}: beside the zip the suite installed (MESHSEG_ADDON_ZIP),
    else built now by scripts/package_addon.sh."""
    if os.environ.get("MESHSEG_ADDON_ZIP"):
        out = Path(os.environ["MESHSEG_ADDON_ZIP"]).resolve().parent
    else:
        out = tmp_path_factory.mktemp("dist")
        run = subprocess.run([os.path.join(ROOT, "scripts", "package_addon.sh"), str(out)],
                             capture_output=True, text=True)
        assert run.returncode == 0, run.stdout + run.stderr
    (legacy,) = out.glob("meshseg-*-legacy.zip")
    (extension,) = out.glob("meshseg-*-linux_x64.zip")
    return {"legacy": str(legacy), "extension": str(extension)}


@pytest.fixture(scope="module")
def addon_zip(dist):
    """The zip a user of this Blender installs: the extension in 4.2+, else the legacy add-on."""
    return dist["extension" if bpy.app.version >= (4, 2, 0) else "legacy"]


def test_zip_has_the_package_folder_at_its_root(dist):
    addon_zip = dist["legacy"]
    names = zipfile.ZipFile(addon_zip).namelist()
    assert os.path.basename(addon_zip) == f"meshseg-{'.'.join(map(str, bl_info()['version']))}-legacy.zip"
    assert all(n.startswith("meshseg/") for n in names)
    for required in ("meshseg/__init__.py", "meshseg/blender/operators.py",
                     "meshseg/models/default_boundary_model.json"):
        assert required in names
    # The wheel's module with OpenMesh, Embree and TBB beside it (RPATH $ORIGIN/libs); no
    # manifest, so that Blender 4.2+ does not take it for the extension.
    assert any(n.startswith("meshseg/_native.") and n.endswith(".so") for n in names)
    assert any(n.startswith("meshseg/libs/libembree3") for n in names)
    assert "meshseg/blender_manifest.toml" not in names
    assert not any("__pycache__" in n or n.endswith(".pyc") for n in names)


def test_install_enable_run_disable_leaves_no_trace(addon_zip, tmp_path):
    out = run_blender(["--factory-startup", "--python-exit-code", "1", "--python", CHECK_INSTALLED,
                       "--", addon_zip, os.path.join(SAMPLES, "static_teddy.blend"), "teddy"],
                      env=temporary_user_env(tmp_path))
    assert "INSTALLED_OK" in out


def test_enable_disable_leaves_no_trace():
    """In this Blender, the add-on under test (conftest)."""
    import addon_utils

    def state():
        return ({n for n in dir(bpy.types) if "MESHSEG" in n.upper()},
                set(bpy.types.Scene.bl_rna.properties.keys()),
                set(bpy.types.Object.bl_rna.properties.keys()),
                set(bpy.context.preferences.addons.keys()))

    before = state()
    for _ in range(2):  # enabling again after a disable works as the first time
        assert addon_utils.enable(ADDON_MODULE, default_set=True) is not None
        assert hasattr(bpy.types, "MESHSEG_PT_segment") and ADDON_MODULE in bpy.context.preferences.addons
        addon_utils.disable(ADDON_MODULE, default_set=True)
        assert state() == before


def test_headless_python_expr_with_the_addon_enabled_in_preferences(addon_zip, tmp_path):
    """A user who installed and enabled the add-on (preferences saved) runs
    `blender -b FILE.blend --python-expr "import bpy; bpy.ops.meshseg.segment()"`."""
    if not bpy.app.binary_path:
        pytest.skip("bpy as a Python module never loads saved preferences (it always starts from "
                    "factory settings; bpy.ops.wm.read_userpref crashes bpy 4.2): Blender only")
    env = temporary_user_env(tmp_path)
    run_blender(["--factory-startup", "--python-exit-code", "1", "--python", CHECK_INSTALLED, "--",
                 addon_zip, os.path.join(SAMPLES, "static_teddy.blend"), "teddy", "--save-userpref"],
                env=env)
    out = run_blender([os.path.join(SAMPLES, "walking_quadruped.blend"), "--python-exit-code", "1",
                       "--python-expr",
                       "import bpy; print(bpy.ops.meshseg.segment()); "
                       "print('SEGMENTS', bpy.context.active_object.meshseg_result.num_segments)"],
                      env=env)
    assert "{'FINISHED'}" in out and "SEGMENTS" in out


def test_headless_python_expr_enabling_from_the_checkout():
    expr = ("import sys; sys.path.insert(0, %r); import addon_utils, bpy; "
            "addon_utils.enable('meshseg', default_set=True); bpy.ops.meshseg.segment(threshold=0.1); "
            "print('SEGMENTS', bpy.context.active_object.meshseg_result.num_segments)") % os.path.join(ROOT, "addon")
    out = run_blender(["--factory-startup", os.path.join(SAMPLES, "waving_arm.blend"),
                       "--python-exit-code", "1", "--python-expr", expr])
    assert "SEGMENTS" in out


def test_segment_blend_script(tmp_path):
    out_blend, out_png = tmp_path / "out.blend", tmp_path / "out.png"
    # The arm at frame 7, where the shipped model finds several segments.
    out = run_blender(["--factory-startup", os.path.join(SAMPLES, "waving_arm.blend"),
                       "--python-exit-code", "1", "--python", os.path.join(ROOT, "scripts", "segment_blend.py"),
                       "--", "--object", "arm", "--frame", "7", "--seams", "--threshold", "0",
                       "--out", str(out_blend), "--render", str(out_png)])
    line = next(l for l in out.splitlines() if l.startswith("segment_blend.py: 'arm'"))
    segments = int(line.split(": ")[2].split()[0])
    assert segments >= 2
    assert "frame 7" in line and "threshold 0," in line and out_png.stat().st_size > 10000
    bpy.ops.wm.open_mainfile(filepath=str(out_blend))
    obj = bpy.data.objects["arm"]
    assert len([g for g in obj.vertex_groups if g.name.startswith("meshseg_segment_")]) == segments
    assert "meshseg_segments" in obj.data.attributes
    seams = np.zeros(len(obj.data.edges), dtype=bool)
    obj.data.edges.foreach_get("use_seam", seams)
    assert seams.any()


def test_segment_blend_script_reports_a_bad_object():
    run = subprocess.run(blender_command("--factory-startup",
                          os.path.join(SAMPLES, "bending_tube.blend"), "--python-exit-code", "1",
                          "--python", os.path.join(ROOT, "scripts", "segment_blend.py"), "--",
                          "--object", "nothing"), capture_output=True, text=True, timeout=120)
    assert run.returncode != 0
    assert "no object 'nothing' (meshes here: tube)" in run.stdout + run.stderr
