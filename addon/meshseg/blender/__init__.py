"""The bpy layer of meshseg. Imported only from meshseg.register(), so that the rest of the
package works without Blender. Operators and panels register here (issue 6 builds them)."""

import bpy  # noqa: F401  (fails loudly outside Blender, by design)

_classes = ()


def register():
    for cls in _classes:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
