"""The bpy layer of meshseg. Imported only from meshseg.register(), so that the rest of the
package works without Blender.

Modules, each importing only those before it: reporting (failures as reports), mesh_io
(evaluated mesh <-> arrays, what the add-on writes on a mesh), interest_edges (the painted
regions), unavailable (the add-on without its compiled module), preferences, properties (panel
settings, last result, panel progress), progress, worker (the modal thread), rig (Extract
Skeleton's stages), operators, panel, fix_result (Merge, Split, Refit Rig and their panel);
rig_preview (a picture of a rig) and rig_export (FBX and glTF of a rig) are for scripts and
register nothing.

Without the compiled module (meshseg.NATIVE_IMPORT_ERROR set) only the preferences and
unavailable's panel and refusing operators are registered; nothing here that needs
meshseg._native is imported then."""

import bpy

from .. import NATIVE_IMPORT_ERROR
from . import preferences

_registered = []


def _classes():
    if NATIVE_IMPORT_ERROR is not None:
        from . import unavailable

        return (*preferences.classes, *unavailable.classes(NATIVE_IMPORT_ERROR))
    from . import fix_result, operators, panel, properties

    # Order matters: property groups before the pointers to them, parent panels before children.
    return (*preferences.classes, *properties.classes, *operators.classes,
            *fix_result.operator_classes, *panel.classes, *fix_result.panel_classes)


def register():
    classes = _classes()
    for cls in classes:
        bpy.utils.register_class(cls)
    _registered[:] = classes
    if NATIVE_IMPORT_ERROR is None:
        from . import properties

        properties.register_properties()


def unregister():
    if NATIVE_IMPORT_ERROR is None:
        from . import operators, properties

        properties.unregister_properties()
        operators.clear_caches()
    for cls in reversed(_registered):
        bpy.utils.unregister_class(cls)
    _registered.clear()
