"""The rig as animators take it out of Blender: the armature "<mesh>_rig" and the rigged copy
"<mesh>_rigged", with the baked bone keys, to FBX or glTF through Blender's own exporters.

FBX: the exporter's defaults (animation baked per action, taken back in at the same frames by
Blender's importer) except: only the two objects, no leaf bones (no extra "_end" bones), and no
key simplification (a key on every frame, as baked). glTF (.glb or .gltf): the defaults, the
two objects only.

Blender's FBX importer connects a bone whose head lies at its parent's tail, and a connected
bone ignores its location keys; the rig's bones translate a little (that is part of the fit),
so after importing an FBX back into Blender, disconnect_bones() (Edit Mode, Alt+P > Disconnect
Bone) makes it replay as exported. Other applications have no connected bones."""

import os

import bpy

from .rig import RIG_SOURCE_PROPERTY

FBX_OPTIONS = dict(use_selection=True, add_leaf_bones=False, bake_anim=True,
                   bake_anim_simplify_factor=0.0)
GLTF_OPTIONS = dict(use_selection=True)
FORMATS = {".fbx": "FBX", ".glb": "glTF", ".gltf": "glTF"}
# The operator and the bundled add-on that provides it, per format.
EXPORTERS = {"FBX": ("EXPORT_SCENE_OT_fbx", "io_scene_fbx"),
             "glTF": ("EXPORT_SCENE_OT_gltf", "io_scene_gltf2")}


def _ensure_exporter(kind):
    """Blender's exporter add-on for `kind`, enabled for this session if it is not (it ships
    with Blender and is on by default; a script's factory settings may lack it)."""
    operator, module = EXPORTERS[kind]
    if not hasattr(bpy.types, operator):
        import addon_utils

        addon_utils.enable(module, default_set=False)
    if not hasattr(bpy.types, operator):
        raise RuntimeError(f"Blender's {kind} exporter ({module}) is not available: enable it "
                           f"in Preferences > Add-ons")


def rig_objects(source):
    """(armature, rigged copy) that Extract Skeleton made from `source` (a source, or either of
    the two). Raises ValueError when there are none."""
    name = source.get(RIG_SOURCE_PROPERTY, source.name)
    made = [o for o in bpy.data.objects if o.get(RIG_SOURCE_PROPERTY) == name]
    rig = next((o for o in made if o.type == 'ARMATURE'), None)
    copy = next((o for o in made if o.type == 'MESH'), None)
    if rig is None or copy is None:
        raise ValueError(f"'{source.name}' has no rig: run Extract Skeleton on it first")
    return rig, copy


def export_rig(context, source, path):
    """Write the rig and the rigged copy of `source` to `path` (.fbx, .glb or .gltf). The
    selection and the active object are as they were afterwards. Returns the format's name."""
    extension = os.path.splitext(path)[1].lower()
    if extension not in FORMATS:
        raise ValueError(f"cannot export to '{path}': the file name must end in "
                         f"{', '.join(FORMATS)}")
    rig, copy = rig_objects(source)
    _ensure_exporter(FORMATS[extension])
    view_layer = context.view_layer
    selected = [o for o in view_layer.objects if o.select_get()]
    active = view_layer.objects.active
    hidden = {o: o.hide_get() for o in (rig, copy)}
    try:
        for obj in selected:
            obj.select_set(False)
        for obj in (rig, copy):
            obj.hide_set(False)  # a hidden object cannot be selected
            obj.select_set(True)
        view_layer.objects.active = rig
        path = os.path.abspath(path)
        if extension == ".fbx":
            result = bpy.ops.export_scene.fbx(filepath=path, **FBX_OPTIONS)
        else:
            result = bpy.ops.export_scene.gltf(
                filepath=path, export_format='GLB' if extension == ".glb" else 'GLTF_SEPARATE',
                **GLTF_OPTIONS)
    finally:
        for obj in (rig, copy):
            obj.select_set(False)
            obj.hide_set(hidden[obj])
        for obj in selected:
            obj.select_set(True)
        view_layer.objects.active = active
    if result != {'FINISHED'}:
        raise RuntimeError(f"the {FORMATS[extension]} exporter did not finish ({result})")
    return FORMATS[extension]


def disconnect_bones(context, armature):
    """Make every bone of `armature` free to translate again (what Blender's FBX importer took
    away, see above). Returns how many were connected."""
    connected = [b.name for b in armature.data.bones if b.use_connect]
    if not connected:
        return 0
    view_layer = context.view_layer
    previous = view_layer.objects.active
    view_layer.objects.active = armature
    try:
        with context.temp_override(active_object=armature, object=armature, edit_object=armature,
                                   selected_objects=[armature]):
            bpy.ops.object.mode_set(mode='EDIT')
            try:
                for name in connected:
                    armature.data.edit_bones[name].use_connect = False
            finally:
                bpy.ops.object.mode_set(mode='OBJECT')
    finally:
        view_layer.objects.active = previous
    return len(connected)
