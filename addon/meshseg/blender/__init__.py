"""The bpy layer of meshseg. Imported only from meshseg.register(), so that the rest of the
package works without Blender.

Modules, each importing only those before it: reporting (failures as reports), mesh_io
(evaluated mesh <-> arrays, what the add-on writes on a mesh), interest_edges (the painted
regions), preferences, properties (panel settings, last result, panel progress), progress,
worker (the modal thread), rig (Extract Skeleton's stages), operators, panel."""

import bpy

from . import operators, panel, preferences, properties

# Order matters: property groups before the pointers to them, parent panels before children.
_classes = (*preferences.classes, *properties.classes, *operators.classes, *panel.classes)


def register():
    for cls in _classes:
        bpy.utils.register_class(cls)
    properties.register_properties()


def unregister():
    properties.unregister_properties()
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
    operators.clear_caches()
