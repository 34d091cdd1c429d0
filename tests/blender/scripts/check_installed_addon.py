"""Run in a Blender whose user scripts and config dirs are temporary (BLENDER_USER_SCRIPTS,
BLENDER_USER_CONFIG; in 4.2+ BLENDER_USER_RESOURCES): install the zip as Preferences > Add-ons >
Install does (in 4.2+ the extension, as Get Extensions > Install from Disk does), enable, segment
a sample, disable, and check that no class or property of the add-on remains registered.

    blender -b --factory-startup --python-exit-code 1 --python check_installed_addon.py -- ZIP BLEND OBJECT [--save-userpref]
"""

import os
import sys

import addon_utils
import bpy

zip_path, blend_path, object_name = sys.argv[sys.argv.index("--") + 1:][:3]
save_userpref = "--save-userpref" in sys.argv


def registered_state():
    return {
        "types": {name for name in dir(bpy.types) if "MESHSEG" in name.upper()},
        "scene_properties": set(bpy.types.Scene.bl_rna.properties.keys()),
        "object_properties": set(bpy.types.Object.bl_rna.properties.keys()),
        "handlers": {name: len(getattr(bpy.app.handlers, name)) for name in dir(bpy.app.handlers)
                     if isinstance(getattr(bpy.app.handlers, name), list)},
        "addons": set(bpy.context.preferences.addons.keys()),
        "meshseg_ops": "meshseg" in dir(bpy.ops),
    }


before = registered_state()
assert not before["types"], before["types"]
if bpy.app.version >= (4, 2, 0):
    assert os.environ.get("BLENDER_USER_RESOURCES"), "needs a temporary BLENDER_USER_RESOURCES"
    name = "bl_ext.user_default.meshseg"
    assert bpy.ops.extensions.package_install_files(filepath=zip_path, repo='user_default',
                                                    enable_on_install=False) == {'FINISHED'}
    installed = os.path.join(bpy.utils.user_resource('EXTENSIONS'), "user_default", "meshseg")
else:
    name = "meshseg"
    assert bpy.ops.preferences.addon_install(filepath=zip_path) == {'FINISHED'}
    installed = os.path.join(bpy.utils.user_resource('SCRIPTS'), "addons", "meshseg")
assert os.path.isfile(os.path.join(installed, "__init__.py")), installed
assert any(n.startswith("_native") for n in os.listdir(installed)), os.listdir(installed)

module = addon_utils.enable(name, default_set=True)
assert module is not None, "enable failed"
assert os.path.dirname(module.__file__) == installed, module.__file__  # the zip's, not a checkout
assert hasattr(bpy.types, "MESHSEG_OT_segment") and hasattr(bpy.types.Scene, "meshseg")
assert name in bpy.context.preferences.addons

bpy.ops.wm.open_mainfile(filepath=blend_path)
obj = bpy.data.objects[object_name]
bpy.context.view_layer.objects.active = obj
assert bpy.ops.meshseg.segment() == {'FINISHED'}
segments = obj.meshseg_result.num_segments
assert segments >= 1 and len([g for g in obj.vertex_groups if g.name.startswith("meshseg_segment_")]) == segments

if save_userpref:
    # Leave it enabled in the saved preferences, as a user who ticked the box would.
    bpy.ops.wm.save_userpref()
    print(f"INSTALLED_OK segments={segments}")
    sys.exit(0)

addon_utils.disable(name, default_set=True)
after = registered_state()
for key in before:
    assert after[key] == before[key], (key, before[key] ^ after[key] if isinstance(before[key], set) else (before[key], after[key]))
print(f"INSTALLED_OK segments={segments}")
