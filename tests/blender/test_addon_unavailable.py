"""Without its compiled module (another platform or Python, a missing library) the add-on still
enables: the preferences and the panel say what is wrong and what it needs, every operator's
poll refuses with that message. Shown with a copy of the add-on whose _native module is a broken
file, in another Blender; plain Python's `import meshseg` still raises the ImportError."""

import json
import os
import shutil
import subprocess

import bpy
import pytest

from addon_helpers import ROOT, addon_names, blender_command

PACKAGE = os.path.join(ROOT, "addon", "meshseg")
CHECK = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scripts", "check_unavailable_addon.py")


def broken_copy(tmp_path, content):
    """tmp_path/scripts/addons/meshseg: the add-on with its compiled module replaced by
    `content` (None: no compiled module at all)."""
    addons = tmp_path / "scripts" / "addons"
    copy = addons / "meshseg"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__", "_native*"))
    names = [n for n in os.listdir(PACKAGE) if n.startswith("_native")] or \
        ["_native.cpython-311-x86_64-linux-gnu.so"]
    if content is not None:
        for name in names:
            (copy / name).write_bytes(content)
    return copy


def run_check(tmp_path):
    env = dict(os.environ)
    env["BLENDER_USER_SCRIPTS"] = str(tmp_path / "scripts")
    env["BLENDER_USER_CONFIG"] = str(tmp_path / "config")
    # 4.2+: no extension (nor its wheel's meshseg on sys.path) from the suite's own profile.
    env["BLENDER_USER_RESOURCES"] = str(tmp_path / "resources")
    run = subprocess.run(blender_command("--factory-startup", "--python-exit-code", "1",
                          "--python", CHECK), capture_output=True, text=True, env=env, timeout=120)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    line = next(l for l in run.stdout.splitlines() if l.startswith("UNAVAILABLE_RESULT "))
    return json.loads(line.split(" ", 1)[1])


@pytest.mark.parametrize("content", [b"not an ELF file\n" * 8, None], ids=["broken", "missing"])
def test_addon_without_its_module_says_why(tmp_path, content):
    broken_copy(tmp_path, content)
    out = run_check(tmp_path)
    assert out["error"] and "ImportError" in out["error"]
    if content is not None:
        assert "invalid ELF header" in out["error"] or "too short" in out["error"]
    needs = "CPython 3.11 on Linux x86-64"
    for name, message in out["operators"].items():
        assert out["poll_" + name] is False, name
        assert "compiled module did not load" in message and needs in message, (name, message)
        assert f"Blender {bpy.app.version_string}," in message, message  # which Blender this is
        assert ("invalid ELF header" if content else "no _native module") in message, message
    for shown in (out["panel"], out["preferences"]):
        assert "compiled module did not load" in shown and needs in shown, shown
        assert ("invalid ELF header" if content else "no _native module") in shown, shown
        assert f"Blender {bpy.app.version_string}," in shown
    if content is not None:  # the whole error; the panel's has no directories
        assert "ImportError" in out["preferences"]
    if content is None:
        assert "no compiled module" in out["panel"]
    assert out["left_after_disable"] == []
    assert out["api"].startswith("meshseg.load_mesh needs the compiled module, which did not load")


def test_a_missing_library_is_named(tmp_path):
    """A module that links to a library the system lacks (as without Debian's libopenmesh1):
    built here against a stand-in library that is then removed."""
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        pytest.skip("no C compiler to build the stand-in module")
    build = tmp_path / "build"
    build.mkdir()
    (build / "gone.c").write_text("int meshseg_gone(void) { return 1; }\n")
    (build / "module.c").write_text("int meshseg_gone(void);\nint PyInit__native(void) { return meshseg_gone(); }\n")
    subprocess.run([compiler, "-shared", "-fPIC", "-o", str(build / "libmeshseg_gone.so.1"),
                    "-Wl,-soname,libmeshseg_gone.so.1", str(build / "gone.c")], check=True)
    module = build / "_native.so"
    subprocess.run([compiler, "-shared", "-fPIC", "-o", str(module), str(build / "module.c"),
                    str(build / "libmeshseg_gone.so.1")], check=True)
    broken_copy(tmp_path, module.read_bytes())
    shutil.rmtree(build)
    out = run_check(tmp_path)
    assert "libmeshseg_gone.so.1: cannot open shared object file" in out["error"]
    assert "A library the module links to is missing: libmeshseg_gone.so.1" in out["panel"]
    assert "libmeshseg_gone.so.1" in out["operators"]["segment"]


def test_plain_python_still_raises_the_import_error(tmp_path):
    broken_copy(tmp_path, b"broken")
    run = subprocess.run(["/usr/bin/python3", "-c", "import meshseg"], capture_output=True,
                         text=True, cwd=str(tmp_path / "scripts" / "addons"), timeout=60)
    assert run.returncode != 0 and "ImportError" in run.stderr, run.stderr


def test_the_stand_in_operators_are_the_add_on_s():
    fix_result, operators, unavailable = addon_names("meshseg.blender", "fix_result", "operators",
                                                     "unavailable")

    assert list(unavailable.OPERATORS) == [(c.bl_idname, c.bl_label) for c in
                                           (*operators.classes, *fix_result.operator_classes)]


def test_the_installed_add_on_names_what_it_is_built_for():
    """From its compiled module's name, or in the 4.2+ extension (whose _native.py imports the
    wheel's module) from the wheel it carries: not the release's constants."""
    unavailable = addon_names("meshseg.blender", "unavailable")
    built_for = unavailable._built_for()
    assert built_for.startswith("CPython 3.11 on Linux x86-64"), built_for
    if os.path.isfile(os.path.join(unavailable.PACKAGE_DIR, "_native.py")):
        assert "(glibc 2." in built_for, built_for
    else:
        assert "glibc" not in built_for, built_for
