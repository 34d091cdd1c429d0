"""Helpers for the add-on tests: the add-on's modules, samples, scene snapshots, reading what
Segment wrote, another Blender's command line."""

import importlib
import os
import sys

import bpy
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SAMPLES = os.path.join(ROOT, "blend_samples")
# file name -> object name
SAMPLE_OBJECTS = {"bending_tube": "tube", "waving_arm": "arm", "walking_quadruped": "quadruped",
                  "static_teddy": "teddy"}
GROUP_PREFIX = "meshseg_segment_"
# The add-on's package as Blender imports it (tests/blender/conftest.py).
ADDON_MODULE = os.environ.get("MESHSEG_ADDON_MODULE", "meshseg")
# Blender as a Python module (bpy from PyPI) has no executable: another Blender is
# tests/blender/scripts/bpy_blender.py, Blender's command line run by this Python.
BPY_BLENDER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scripts", "bpy_blender.py")


def addon_names(module, *names):
    """`from module import names` from the add-on's own copy of the package (in an extension
    `meshseg` is the wheel's package, bl_ext.user_default.meshseg the registered add-on):
    addon_names("meshseg.blender", "operators") is that operators module. One name: the object;
    several: a tuple."""
    assert module == "meshseg" or module.startswith("meshseg."), module
    package = importlib.import_module(ADDON_MODULE + module[len("meshseg"):])
    out = []
    for name in names:
        if not hasattr(package, name):  # a submodule not imported yet
            importlib.import_module(f"{package.__name__}.{name}")
        out.append(getattr(package, name))
    return out[0] if len(out) == 1 else tuple(out)


def blender_command(*args):
    """The command line of another headless Blender running `args` (after -b)."""
    if bpy.app.binary_path:
        return [bpy.app.binary_path, "-b", *args]
    return [sys.executable, BPY_BLENDER, "-b", *args]


def open_sample(name, frame=1):
    """Open blend_samples/NAME.blend at `frame`; return its mesh object, active and selected."""
    bpy.ops.wm.open_mainfile(filepath=os.path.join(SAMPLES, name + ".blend"))
    bpy.context.scene.frame_set(frame)
    obj = bpy.data.objects[SAMPLE_OBJECTS[name]]
    make_active(obj)
    return obj


def make_active(obj):
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


def new_mesh_object(name, vertices, faces, edges=()):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(v) for v in vertices], list(edges), [tuple(f) for f in faces])
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    make_active(obj)
    return obj


def empty_scene():
    """An empty scene. (Not read_factory_settings: that also resets the preferences and so
    disables the add-on.)"""
    bpy.ops.wm.read_homefile(use_empty=True)


def array(collection, attribute, dtype, width=1):
    out = np.empty(len(collection) * width, dtype=dtype)
    collection.foreach_get(attribute, out)
    return out.reshape(-1, width) if width > 1 else out


def group_weights(obj):
    """{group name: {vertex index: weight}} of every vertex group."""
    names = {g.index: g.name for g in obj.vertex_groups}
    out = {name: {} for name in names.values()}
    for vertex in obj.data.vertices:
        for element in vertex.groups:
            out[names[element.group]][vertex.index] = round(element.weight, 6)
    return out


def snapshot():
    """Everything a failed or undone operator must leave as it was, per object: positions,
    shape keys, vertex groups and weights, mesh attributes (names, domains, values), seams,
    and the last-result summary."""
    state = {}
    for obj in bpy.data.objects:
        entry = {"type": obj.type, "matrix": np.array(obj.matrix_world).round(9).tolist()}
        summary = getattr(obj, "meshseg_result", None)
        if summary is not None:
            entry["summary"] = (summary.has_segmentation, summary.num_segments, summary.frame)
        if obj.type == 'MESH':
            mesh = obj.data
            entry["co"] = array(mesh.vertices, "co", np.float32, 3).tobytes()
            entry["groups"] = group_weights(obj)
            entry["seams"] = array(mesh.edges, "use_seam", bool).tobytes()
            entry["attributes"] = {}
            for attribute in mesh.attributes:
                if attribute.name.startswith("."):
                    continue  # selection and other internal layers
                key = "color" if attribute.data_type in ('BYTE_COLOR', 'FLOAT_COLOR') else "value"
                if attribute.data_type in ('FLOAT_VECTOR',):
                    key = "vector"
                values = np.empty(len(attribute.data) * (4 if key == "color" else 3 if key == "vector" else 1),
                                  dtype=bool if attribute.data_type == 'BOOLEAN' else np.float64
                                  if attribute.data_type not in ('INT',) else np.int32)
                attribute.data.foreach_get(key, values)
                entry["attributes"][attribute.name] = (attribute.domain, attribute.data_type, values.tobytes())
            if mesh.shape_keys is not None:
                entry["shape_keys"] = {k.name: array(k.data, "co", np.float32, 3).tobytes()
                                       for k in mesh.shape_keys.key_blocks}
        state[obj.name] = entry
    return state


def segment_membership(obj):
    """#V by #our-groups 0/1 matrix (weight 1 required) and the group names in label order."""
    ours = sorted(g.name for g in obj.vertex_groups if g.name.startswith(GROUP_PREFIX))
    column = {obj.vertex_groups[name].index: k for k, name in enumerate(ours)}
    member = np.zeros((len(obj.data.vertices), len(ours)), dtype=np.int32)
    for vertex in obj.data.vertices:
        for element in vertex.groups:
            if element.group in column:
                assert abs(element.weight - 1.0) < 1e-6
                member[vertex.index, column[element.group]] += 1
    return member, ours


def polygon_segment_index(mesh):
    attribute = mesh.attributes["meshseg_segment_index"]
    assert (attribute.domain, attribute.data_type) == ('FACE', 'INT')
    return array(attribute.data, "value", np.int32)


def corner_colors_srgb(mesh):
    attribute = mesh.attributes["meshseg_segments"]
    assert (attribute.domain, attribute.data_type) == ('CORNER', 'BYTE_COLOR')
    return np.round(array(attribute.data, "color_srgb", np.float32, 4)[:, :3] * 255).astype(int)


def loop_polygons(mesh):
    starts = array(mesh.polygons, "loop_start", np.int32)
    totals = array(mesh.polygons, "loop_total", np.int32)
    owner = np.empty(len(mesh.loops), dtype=np.int32)
    for p, (start, total) in enumerate(zip(starts, totals)):
        owner[start:start + total] = p
    return owner


def _rna_values(struct):
    """The plain (non-pointer, non-collection) properties of an RNA struct, pointers to IDs by
    name: enough to see any setting of a modifier or a property group change."""
    out = {}
    for prop in struct.bl_rna.properties:
        if prop.identifier in ("rna_type",):
            continue
        value = getattr(struct, prop.identifier, None)
        if prop.type == 'POINTER':
            out[prop.identifier] = getattr(value, "name", None) if isinstance(value, bpy.types.ID) else None
        elif prop.type != 'COLLECTION':
            out[prop.identifier] = tuple(value) if hasattr(value, "__len__") and not isinstance(value, str) else value
    return out


def full_snapshot():
    """snapshot() and the rest of the scene a cancelled operator must leave as it was: every
    data-block by name, per object its data, parent, visibility, selection, modifiers (every
    setting), custom properties, action, vertex group names, shape key values and the whole
    last-result summary; the active object, the mode, the frame."""
    context = bpy.context
    state = {"objects": snapshot(), "data_blocks": {}}
    for collection in ("objects", "meshes", "armatures", "actions", "materials", "cameras",
                       "node_groups", "images", "collections", "shape_keys"):
        state["data_blocks"][collection] = sorted(item.name for item in getattr(bpy.data, collection))
    for obj in bpy.data.objects:
        entry = state["objects"][obj.name]
        entry["data"] = obj.data.name if obj.data is not None else None
        entry["parent"] = obj.parent.name if obj.parent is not None else None
        entry["hidden"] = (obj.hide_get(), obj.hide_viewport, obj.hide_render)
        entry["selected"] = obj.select_get()
        entry["modifiers"] = [_rna_values(m) for m in obj.modifiers]
        entry["custom"] = sorted(obj.keys())
        entry["action"] = (obj.animation_data.action.name if obj.animation_data is not None
                           and obj.animation_data.action is not None else None)
        entry["vertex_groups"] = [g.name for g in obj.vertex_groups]
        entry["active_group"] = obj.vertex_groups.active_index
        summary = getattr(obj, "meshseg_result", None)
        if summary is not None:
            entry["summary"] = _rna_values(summary)
        if obj.type == 'MESH' and obj.data.shape_keys is not None:
            entry["shape_key_values"] = [(k.name, k.value, k.mute) for k in obj.data.shape_keys.key_blocks]
        if obj.type == 'ARMATURE':
            entry["bones"] = [(b.name, np.array(b.matrix_local).round(6).tolist()) for b in obj.data.bones]
    active = context.view_layer.objects.active
    state["active"] = active.name if active is not None else None
    state["mode"] = context.mode
    state["frame"] = (context.scene.frame_current, context.scene.frame_subframe)
    state["settings"] = _rna_values(context.scene.meshseg)
    return state
