#!/usr/bin/env bash
# Package the Blender add-on: dist/meshseg-VERSION.zip (or OUT_DIR/meshseg-VERSION.zip) with
# the package folder meshseg/ at the zip root, as Preferences > Add-ons > Install (3.4+) and
# Install from Disk (4.2+ extensions, via blender_manifest.toml) take it. It holds the Python
# code, the compiled module _native*.so and the shipped model; no caches, no tests.
# Usage: scripts/package_addon.sh [OUT_DIR]    (builds first: ./scripts/setup.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
out_dir=$(realpath -m "${1:-dist}")

./scripts/setup.sh
native=$(ls addon/meshseg/_native*.so)
version=$(/usr/bin/python3 -c 'import ast, sys
tree = ast.parse(open("addon/meshseg/__init__.py").read())
info = next(n.value for n in tree.body if isinstance(n, ast.Assign) and n.targets[0].id == "bl_info")
print(".".join(map(str, ast.literal_eval(info)["version"])))')
manifest_version=$(sed -n 's/^version = "\(.*\)"/\1/p' addon/meshseg/blender_manifest.toml)
if [[ "$version" != "$manifest_version" ]]; then
  echo "package_addon.sh: bl_info version $version differs from blender_manifest.toml $manifest_version" >&2
  exit 1
fi

mkdir -p "$out_dir"
zip_path="$out_dir/meshseg-$version.zip"
rm -f "$zip_path"
# Python's zipfile: deterministic order, no dependence on the zip command being installed.
/usr/bin/python3 - "$zip_path" <<'PY'
import os, sys, zipfile
zip_path = sys.argv[1]
with zipfile.ZipFile(zip_path, "w", zipfile.ZIP_DEFLATED) as archive:
    for folder, dirs, files in os.walk("addon/meshseg"):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for name in sorted(files):
            if name.endswith((".pyc", ".tmp")):
                continue
            path = os.path.join(folder, name)
            archive.write(path, os.path.relpath(path, "addon"))
PY
echo "package_addon.sh: wrote $zip_path ($(du -h "$zip_path" | cut -f1), $(basename "$native") inside)"
