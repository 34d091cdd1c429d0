#!/usr/bin/env bash
# Package the Blender add-on into dist/ (or OUT_DIR), two zips, each with the package folder
# meshseg/ at its root, and the wheel they are made from:
#   meshseg-VERSION-linux_x64.zip  Blender 4.2+ extension (Get Extensions > Install from Disk):
#       the Python package with its model, blender_manifest.toml, wheels/ holding the
#       self-contained wheel (which Blender installs into its extensions' site-packages) and
#       _native.py (scripts/extension_native.py), which imports the compiled module from it.
#       One binary, in the wheel; the add-on's Python code is the extension's own copy, so its
#       relative imports and __package__ (bl_ext.REPO.meshseg) are those of the extension.
#   meshseg-VERSION-legacy.zip     legacy add-on for Blender 3.4 to 4.1 running Python 3.11
#       (Debian 12's Blender 3.4; Preferences > Add-ons > Install): the same Python package with
#       the wheel's compiled module and its libraries inside it (meshseg/libs, RPATH
#       $ORIGIN/libs), no manifest. Official 3.4 to 4.1 builds run Python 3.10: not supported.
#   meshseg-VERSION-cp311-cp311-manylinux_*.whl   from scripts/build_wheel.sh
# No caches, no tests, no developer build (addon/meshseg/_native*.so) in either zip.
# Usage: scripts/package_addon.sh [OUT_DIR]   (MESHSEG_WHEEL=PATH: package that wheel, no build)
set -euo pipefail
cd "$(dirname "$0")/.."
out_dir=$(realpath -m "${1:-dist}")

version=$(python3 -c 'import ast, sys
tree = ast.parse(open("addon/meshseg/__init__.py").read())
info = next(n.value for n in tree.body if isinstance(n, ast.Assign) and n.targets[0].id == "bl_info")
print(".".join(map(str, ast.literal_eval(info)["version"])))')
manifest_version=$(sed -n 's/^version = "\(.*\)"/\1/p' addon/meshseg/blender_manifest.toml)
if [[ "$version" != "$manifest_version" ]]; then
  echo "package_addon.sh: bl_info version $version differs from blender_manifest.toml $manifest_version" >&2
  exit 1
fi

if [[ -n "${MESHSEG_WHEEL:-}" ]]; then
  wheel=$(realpath "$MESHSEG_WHEEL")
  mkdir -p "$out_dir"
  [[ "$(dirname "$wheel")" == "$out_dir" ]] || cp "$wheel" "$out_dir/"
else
  # Its progress goes to stderr as it comes (the first build compiles for minutes).
  wheel=$(./scripts/build_wheel.sh "$out_dir")
fi
[[ "$(basename "$wheel")" == meshseg-"$version"-* ]] ||
  { echo "package_addon.sh: wheel $wheel is not version $version (pyproject.toml)" >&2; exit 1; }

rm -f "$out_dir"/meshseg-*.zip
command -v patchelf >/dev/null || PATH="$PWD/build/wheel-tools/bin:$PATH"
command -v patchelf >/dev/null || { echo "package_addon.sh: needs patchelf (scripts/build_wheel.sh installs it)" >&2; exit 1; }
python3 - "$out_dir" "$version" "$wheel" <<'PY'
import os, re, shutil, subprocess, sys, tempfile, zipfile

out_dir, version, wheel = sys.argv[1:]
wheel_name = os.path.basename(wheel)


def package_files():
    """(path on disk, name in the zip) of the checkout's package, sorted, without caches or
    the developer build's compiled module."""
    for folder, dirs, files in os.walk("addon/meshseg"):
        dirs[:] = sorted(d for d in dirs if d not in ("__pycache__", "wheels", "libs"))
        for name in sorted(files):
            if name.endswith((".pyc", ".tmp", ".so")) or ".so." in name:
                continue
            path = os.path.join(folder, name)
            yield path, os.path.relpath(path, "addon")


# Blender 4.2+ extension.
manifest = open("addon/meshseg/blender_manifest.toml").read()
listed = re.search(r'^wheels = \["\./wheels/(.*)"\]$', manifest, re.M)
if listed is None:
    sys.exit("package_addon.sh: blender_manifest.toml has no one-line wheels = [\"./wheels/...\"]")
if listed.group(1) != wheel_name:
    # The tag is auditwheel's (the oldest glibc the build toolchain allows): name what was built.
    print(f"package_addon.sh: note: blender_manifest.toml lists {listed.group(1)}, built "
          f"{wheel_name}; the zip lists the built one", file=sys.stderr)
    manifest = manifest.replace(listed.group(1), wheel_name)
extension = os.path.join(out_dir, f"meshseg-{version}-linux_x64.zip")
with zipfile.ZipFile(extension, "w", zipfile.ZIP_DEFLATED) as archive:
    for path, name in package_files():
        if name == "meshseg/blender_manifest.toml":
            archive.writestr(name, manifest)
        else:
            archive.write(path, name)
    archive.write("scripts/extension_native.py", "meshseg/_native.py")
    # Stored, not deflated: a wheel is a zip already.
    archive.write(wheel, f"meshseg/wheels/{wheel_name}", compress_type=zipfile.ZIP_STORED)

# Legacy add-on: the wheel's module and libraries moved into the package.
legacy = os.path.join(out_dir, f"meshseg-{version}-legacy.zip")
with tempfile.TemporaryDirectory() as tmp, zipfile.ZipFile(wheel) as source, \
        zipfile.ZipFile(legacy, "w", zipfile.ZIP_DEFLATED) as archive:
    for path, name in package_files():
        if name != "meshseg/blender_manifest.toml":
            archive.write(path, name)
    for name in source.namelist():
        if name.endswith("/"):
            continue
        if name.startswith("meshseg.libs/"):
            archive.writestr("meshseg/libs/" + name.split("/", 1)[1], source.read(name))
        elif re.fullmatch(r"meshseg/_native\..*\.so", name):
            module = source.extract(name, tmp)
            subprocess.run(["patchelf", "--set-rpath", "$ORIGIN/libs", module], check=True)
            archive.write(module, name)
for path in (extension, legacy):
    print(f"package_addon.sh: wrote {path} ({os.path.getsize(path) / 1e6:.1f} MB)")
PY
