"""Run with a bpy (Blender 4.2+ as a Python module) whose user resources are a temporary
directory (BLENDER_USER_RESOURCES): install the extension zip as Get Extensions > Install from
Disk does, enabled on install, check that the compiled module and its libraries are the
wheel's, segment a sample, disable and uninstall.

    BLENDER_USER_RESOURCES=TMP VENV/bin/python check_extension.py ZIP BLEND OBJECT
"""

import os
import sys

import bpy

zip_path, blend_path, object_name = sys.argv[1:4]
MODULE = "bl_ext.user_default.meshseg"
extensions = bpy.utils.user_resource('EXTENSIONS')
assert extensions.startswith(os.environ["BLENDER_USER_RESOURCES"]), extensions
assert not any("MESHSEG" in name.upper() for name in dir(bpy.types))

result = bpy.ops.extensions.package_install_files(filepath=zip_path, repo='user_default',
                                                  enable_on_install=True)
assert result == {'FINISHED'}, result
assert MODULE in bpy.context.preferences.addons, list(bpy.context.preferences.addons.keys())
assert hasattr(bpy.types, "MESHSEG_OT_segment") and hasattr(bpy.types.Scene, "meshseg")

package = sys.modules[MODULE]
assert os.path.dirname(package.__file__) == os.path.join(extensions, "user_default", "meshseg")
native = sys.modules[MODULE + "._native"]
site_packages = os.path.join(extensions, ".local", "lib",
                             f"python{sys.version_info[0]}.{sys.version_info[1]}", "site-packages")
assert native.__file__.startswith(os.path.join(site_packages, "meshseg", "_native.")), native.__file__
assert native is sys.modules["meshseg._native"]  # one module object, the wheel's
# The libraries the module loaded: the wheel's copies, none from the system. (Blender carries
# its own TBB 2020, libtbb.so.2, beside bpy: another soname, other symbols.)
blender_libs = os.path.join(bpy.utils.resource_path('LOCAL'), os.pardir, "lib")  # bpy/lib
blender_libs = os.path.normpath(blender_libs) + os.sep
with open("/proc/self/maps") as maps:
    loaded = {line.split()[-1] for line in maps if ".so" in line and not line.split()[-1].startswith(blender_libs)}
for library in ("libOpenMeshCore", "libembree3", "libtbb"):
    paths = {p for p in loaded if os.path.basename(p).startswith(library)}
    assert paths and all(p.startswith(os.path.join(site_packages, "meshseg.libs")) for p in paths), (library, paths)

bpy.ops.wm.open_mainfile(filepath=blend_path)
assert MODULE in bpy.context.preferences.addons  # loading a file keeps the add-on
obj = bpy.data.objects[object_name]
for other in bpy.context.view_layer.objects:
    other.select_set(False)
obj.select_set(True)
bpy.context.view_layer.objects.active = obj
assert bpy.ops.meshseg.segment() == {'FINISHED'}
segments = obj.meshseg_result.num_segments
groups = [g for g in obj.vertex_groups if g.name.startswith("meshseg_segment_")]
assert segments >= 1 and len(groups) == segments, (segments, len(groups))

repo_index = next(i for i, repo in enumerate(bpy.context.preferences.extensions.repos)
                  if repo.module == "user_default")
assert bpy.ops.extensions.package_uninstall(repo_index=repo_index, pkg_id="meshseg") == {'FINISHED'}
assert MODULE not in bpy.context.preferences.addons
assert not any("MESHSEG" in name.upper() for name in dir(bpy.types))
print(f"EXTENSION_OK blender={bpy.app.version_string} segments={segments}")
# bpy 4.2 as a Python module segfaults at exit after package_uninstall of this extension
# (bpy_class_free from the static ~SpaceType after Python is finalized; bpy 4.5 does not, nor
# does enable, segment, disable without the uninstall; see tests/blender/run_in_bpy.py).
# Everything above has been checked: leave now.
sys.stdout.flush()
os._exit(0)
