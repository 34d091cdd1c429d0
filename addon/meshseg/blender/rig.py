"""Extract Skeleton: animated mesh -> Armature, weights, baked bone keys.

Three steps, like Segment (see worker.py): prepare_rig (main thread: reads the evaluated mesh
on every frame) -> compute_rig (no bpy: meshseg.animation.extract_skeleton) -> apply_rig
(main thread: writes, in named stages).

Design (documented in the README too):

* Space: the frames are read in the mesh object's own space (the evaluated mesh, before
  matrix_world), which is the space modifiers and an armature deform in. The armature object
  takes the source object's parent and transform, so its bones line up with the mesh
  whatever the object's transform; animation of the object's transform itself is not part of
  the extracted motion.
* The rest pose is the first frame of the range (extract_skeleton's reference frame).
* The source object is never modified. The rig goes onto a *rigged copy* "<mesh>_rigged":
  the source's mesh data copied (UVs, materials, attributes, the user's vertex groups), its
  vertices set to the rest-pose positions, without shape keys or modifiers (they are the
  source animation, which would otherwise play on top of the armature's), parented to the
  armature "<mesh>_rig" and deformed by an Armature modifier. The source is hidden (viewport
  and render) when hide_source is on; unhide it to compare. Running again on the source (or
  on its rigged copy) replaces the rig and the copy made before.
* Bone names: the result's bone_names (Blender's convention: "leg_1.L", "spine_2", "head";
  mirrored bones ".L" / ".R", so pose mirroring works); "meshseg_bone_NNN" for a result
  without them. Bone s deforms segment s. With the root_bone option (default) each connected
  part also has a bone "root" at its volume centre that deforms nothing (use_deform off, no
  vertex group): the parent of the part's root bone ("body"), keyed with its motion, so that
  posing "root" moves the whole figure.
* Vertex groups on the copy: the deforming groups are named after the bones (skin weights, up
  to four per vertex; a user's group of the same name on the copy is replaced); the
  segmentation is written as Segment writes it (groups "meshseg_segment_NNN" with weight 1,
  every vertex in exactly one; face colours). The Armature modifier only uses groups named
  like a bone, so the segment groups do not deform.
"""

from dataclasses import dataclass

import bpy
import numpy as np
from mathutils import Matrix, Vector

from ..polygons import (PolygonMesh, compact_triangles, nearest_vertices, polygon_labels_by_area,
                        triangle_areas)
from ..progress import Stopwatch
from ..segmentation import segment_colors
from . import mesh_io

BONE_PREFIX = "meshseg_bone_"
RIG_SOURCE_PROPERTY = "meshseg_rig_source"  # on the armature and the copy: the source's name
MODIFIER_NAME = "meshseg_rig"


def bone_name(segment):
    return f"{BONE_PREFIX}{segment:03d}"


def bone_names(result):
    """The name of each bone: the result's (bone_names.h), else bone_name(s)."""
    names = list(getattr(result, "bone_names", None) or [])
    if len(names) == result.num_bones and len(set(names)) == len(names) and all(names):
        return names
    return [bone_name(s) for s in range(result.num_bones)]


def root_bones(result):
    """(names, children) of the result's non-deforming root bones (none for a result without)."""
    children = [int(c) for c in getattr(result, "root_bone_children", [])]
    names = list(getattr(result, "root_bone_names", None) or [])
    if len(names) != len(children) or not all(names):
        names = [f"{BONE_PREFIX}root_{r:03d}" for r in range(len(children))]
    taken = set(bone_names(result))
    names = [n if n not in taken else f"{BONE_PREFIX}root_{r:03d}" for r, n in enumerate(names)]
    return names, children


def armature_bones(result):
    """Every bone of the armature in order, the deforming bones then the root bones: (names,
    parents into that order, rest matrices (N, 4, 4), transform index per bone (the root
    bones: their child's, whose motion they carry))."""
    names = bone_names(result)
    extra, children = root_bones(result)
    S = result.num_bones
    parents = np.array(result.bone_parents, dtype=np.int64)
    for r, child in enumerate(children):
        parents[child] = S + r
    parents = np.concatenate([parents, -np.ones(len(children), dtype=np.int64)])
    rest = np.concatenate([result.rest_matrices(),
                           np.asarray(result.root_bone_rest_matrices).reshape(-1, 4, 4)])
    motion = np.concatenate([np.arange(S), np.array(children, dtype=np.int64)])
    return names + extra, parents, rest, motion


# ---- prepare (main thread) ------------------------------------------------------------------

@dataclass
class RigJob:
    object_name: str
    mesh: PolygonMesh  # the rest (first) frame, object space
    frames: np.ndarray  # (K, #V, 3) object space
    frame_numbers: list
    model_path: str
    step: int
    options: dict  # extract_skeleton options
    bake_keys: bool
    connect_bones: bool
    hide_source: bool
    notes: list  # said with the result's warnings (e.g. the frames dropped as held)


def rig_source(obj):
    """The object to extract from: obj, or the source of a rigged copy or rig we made."""
    name = obj.get(RIG_SOURCE_PROPERTY) if obj is not None else None
    source = bpy.data.objects.get(name) if isinstance(name, str) else None
    return source if source is not None and source.type == 'MESH' else obj


def prepare_rig(context, obj, settings, model_path):
    scene = context.scene
    start, end = settings.frame_range(scene)
    if end < start:
        raise mesh_io.MeshInputError(f"the frame range {start}-{end} is empty")
    if end - start + 1 < 2:
        raise mesh_io.MeshInputError("a skeleton needs at least two frames of motion")
    caches = mesh_io.check_mesh_caches(obj)
    frame_numbers = list(range(start, end + 1))
    current = scene.frame_current, scene.frame_subframe
    scene.frame_set(start)
    try:
        mesh = mesh_io.read_polygon_mesh(context, obj, world_space=False)
    finally:
        scene.frame_set(current[0], subframe=current[1])
    frames = mesh_io.read_frames(context, obj, frame_numbers)
    tolerance = 1e-6 * max(np.ptp(frames[0], axis=0).max(), 1e-12)
    moved = moving_frames(frames, tolerance)
    if moved < 2:
        raise mesh_io.MeshInputError(
            f"'{obj.name}' does not move over frames {start}-{end}: a skeleton needs an animated "
            f"mesh (shape keys, a Mesh Cache modifier or any deformer)")
    notes = []
    if moved < len(frame_numbers):
        notes.append(held_frames_note(frame_numbers, moved, caches))
        frames, frame_numbers = frames[:moved], frame_numbers[:moved]
    return RigJob(obj.name, mesh, frames, frame_numbers, model_path, settings.step,
                  settings.skeleton_options(), settings.bake_keys, settings.connect_bones,
                  settings.hide_source, notes)


def moving_frames(frames, tolerance):
    """How many leading frames to fit: up to the last one that differs from the one before it
    (by more than tolerance). The frames after it repeat it, as a scene range past the end of
    a cache or of the shape-key keys does; fitted, they would weigh that pose many times over,
    and the baked keys hold the last pose after their end anyway. 1: nothing moves."""
    if len(frames) < 2:
        return len(frames)
    step = np.abs(np.diff(frames, axis=0)).max(axis=(1, 2))
    changed = np.flatnonzero(step > tolerance)
    return int(changed[-1]) + 2 if len(changed) else 1


def held_frames_note(frame_numbers, moved, caches):
    last = frame_numbers[moved - 1]
    lengths = "".join(f"; Mesh Cache '{c.modifier}' holds {c.frames} frames" for c in caches)
    return (f"frames {last + 1}-{frame_numbers[-1]} repeat frame {last}{lengths}: fitted "
            f"frames {frame_numbers[0]}-{last}, the rig holds the last pose after them. To fit "
            f"only the motion, set the range to {frame_numbers[0]}-{last} (the scene's End, or "
            f"Scene Range off and End)")


# ---- compute (no bpy) -----------------------------------------------------------------------

@dataclass
class RigComputation:
    result: object  # meshseg.animation.SkeletonResult on the used vertices
    vertex_labels: np.ndarray  # (#V) every vertex of the mesh
    weights: np.ndarray  # (#V, S)
    polygon_labels: np.ndarray  # (#P)
    loose_vertices: np.ndarray
    seconds: float


def compute_rig(job, report, load_model):
    from ..animation import extract_skeleton

    timer = Stopwatch()
    mesh = job.mesh
    compact = compact_triangles(mesh)
    used = compact.used
    report(0.0, f"loading the model for '{job.object_name}'")
    model = load_model(job.model_path)

    def progress(fraction, message):
        report(fraction, f"{message} ('{job.object_name}')")
        return True

    result = extract_skeleton(compact.F, job.frames[:, used], step=job.step, model=model,
                              progress=progress, **job.options)
    return rig_computation(job, compact, result, timer)


def rig_computation(job, compact, result, timer):
    """The RigComputation of a SkeletonResult on compact's vertices (Extract Skeleton's, or
    Refit Rig's, fix_result.py): every vertex of the mesh gets its labels and weights."""
    mesh = job.mesh
    used = compact.used
    result.warnings[:0] = job.notes
    vertex_labels = np.empty(len(mesh.V), dtype=np.int32)
    weights = np.zeros((len(mesh.V), result.num_segments))
    vertex_labels[used] = result.vertex_labels
    weights[used] = result.weights
    loose = compact.loose
    if len(loose):
        # A vertex in no face follows its nearest vertex that is in one.
        nearest = nearest_vertices(mesh.V, loose, used)
        vertex_labels[loose] = vertex_labels[nearest]
        weights[loose] = weights[nearest]
        result.warnings.append(f"{len(loose)} loose vertex(es) in no face follow the nearest bone")
    polygon_labels = polygon_labels_by_area(mesh, result.face_labels,
                                            triangle_areas(compact.V, compact.F)).astype(np.int32)
    return RigComputation(result, vertex_labels, weights, polygon_labels, loose, timer.seconds())


# ---- apply (main thread), stage by stage ------------------------------------------------------

def safe_bones(heads, tails, diagonal):
    """Heads and tails with every bone at least a small length long: Blender silently drops
    zero-length bones when leaving Edit Mode. A short bone is lengthened along its own
    direction (the rest matrix's y), so its rest matrix stays the result's."""
    heads, tails = np.array(heads, float), np.array(tails, float)
    minimum = 1e-3 * max(diagonal, 1e-9)
    along = tails - heads
    length = np.linalg.norm(along, axis=1)
    short = length < minimum
    direction = np.where(length[:, None] > 0, along / np.maximum(length, 1e-300)[:, None],
                         np.array([0.0, 0.0, 1.0]))
    tails[short] = heads[short] + minimum * direction[short]
    return heads, tails


def remove_previous_rig(source):
    """Objects an earlier run made from this source (the rig and the copy), and their data."""
    for obj in [o for o in bpy.data.objects if o.get(RIG_SOURCE_PROPERTY) == source.name]:
        data = obj.data
        bpy.data.objects.remove(obj)
        if data is not None and data.users == 0:
            if isinstance(data, bpy.types.Armature):
                bpy.data.armatures.remove(data)
            elif isinstance(data, bpy.types.Mesh):
                bpy.data.meshes.remove(data)


def stage_create_armature_object(context, source):
    armature = bpy.data.armatures.new(f"{source.name}_rig")
    armature.display_type = 'STICK'
    rig = bpy.data.objects.new(f"{source.name}_rig", armature)
    rig[RIG_SOURCE_PROPERTY] = source.name
    rig.show_in_front = True
    for collection in source.users_collection:
        collection.objects.link(rig)
    # The source's place in the scene: bones (object space of the source) line up with it.
    rig.parent = source.parent
    rig.parent_type = source.parent_type
    rig.matrix_parent_inverse = source.matrix_parent_inverse.copy()
    rig.matrix_basis = source.matrix_basis.copy()
    return rig


def stage_build_bones(context, rig, result, connect_bones):
    """All bones in one Edit Mode pass: each bone's rest matrix as the result gives it
    (result.rest_matrices(): head, direction and roll, Bone.matrix_local's convention) at its
    length, then parents and connection."""
    names, parents, rest, _ = armature_bones(result)
    S = result.num_bones
    heads = np.concatenate([result.bone_heads, np.reshape(result.root_bone_heads, (-1, 3))])
    tails = np.concatenate([result.bone_tails, np.reshape(result.root_bone_tails, (-1, 3))])
    heads, tails = safe_bones(heads, tails, result.bbox_diagonal)
    view_layer = context.view_layer
    previous_active = view_layer.objects.active
    view_layer.objects.active = rig
    try:
        with context.temp_override(active_object=rig, object=rig, selected_objects=[rig],
                                   edit_object=rig):
            bpy.ops.object.mode_set(mode='EDIT')
            try:
                edit_bones = rig.data.edit_bones
                created = []
                for s, name in enumerate(names):
                    bone = edit_bones.new(name)
                    # head and tail give the length, which setting the matrix keeps.
                    bone.head, bone.tail = Vector(heads[s]), Vector(tails[s])
                    bone.matrix = Matrix(rest[s].tolist())
                    bone.use_deform = s < S  # a root bone only carries the figure
                    created.append(bone)
                for s, parent in enumerate(parents):
                    if parent >= 0:
                        created[s].parent = created[parent]
                        created[s].use_connect = bool(connect_bones and parent < S
                                                      and result.bone_connected[s])
            finally:
                bpy.ops.object.mode_set(mode='OBJECT')
    finally:
        view_layer.objects.active = previous_active
    if len(rig.data.bones) != len(names):
        raise RuntimeError(f"{len(names) - len(rig.data.bones)} bone(s) were lost in Edit Mode")


def stage_create_rigged_copy(context, source, rig, job):
    """The source's mesh data and groups on a new object, at rest (first frame) positions,
    without the source animation (shape keys, modifiers)."""
    copy = source.copy()
    copy.data = source.data.copy()
    copy.name = copy.data.name = f"{source.name}_rigged"
    copy[RIG_SOURCE_PROPERTY] = source.name
    # The source's summary came along; the copy's segmentation is the skeleton's (stored later).
    copy.meshseg_result.has_segmentation = False
    copy.animation_data_clear()
    for collection in source.users_collection:
        collection.objects.link(copy)
    copy.modifiers.clear()
    if copy.data.shape_keys is not None:
        copy.shape_key_clear()
    copy.data.vertices.foreach_set("co", job.frames[0].astype(np.float32).ravel())
    copy.data.update()
    copy.parent = rig
    copy.parent_type = 'OBJECT'
    copy.matrix_parent_inverse = Matrix.Identity(4)
    copy.matrix_basis = Matrix.Identity(4)
    copy.hide_set(False)
    copy.hide_render = False
    return copy


def stage_write_weights(copy, computation):
    """One deforming group per bone with its skin weights, grouped by equal weight so that a
    group takes a handful of add() calls, not one per vertex."""
    groups = copy.vertex_groups
    weights = computation.weights
    names = bone_names(computation.result)
    for s in range(weights.shape[1]):
        if names[s] in groups:  # a user's group of a bone's name would deform instead
            groups.remove(groups[names[s]])
        group = groups.new(name=names[s])
        column = np.round(weights[:, s], 5)
        nonzero = np.flatnonzero(column > 0)
        values, inverse = np.unique(column[nonzero], return_inverse=True)
        order = np.argsort(inverse, kind="stable")
        bounds = np.searchsorted(inverse[order], np.arange(len(values) + 1))
        for k, value in enumerate(values):
            group.add(nonzero[order[bounds[k]:bounds[k + 1]]].tolist(), float(value), 'REPLACE')


def stage_write_segmentation(copy, computation):
    result = computation.result
    mesh_io.write_segment_groups(copy, computation.vertex_labels, result.num_segments)
    mesh_io.write_segment_attributes(copy.data, computation.polygon_labels,
                                     segment_colors(result.num_segments))
    copy.data.update()


def stage_add_armature_modifier(copy, rig):
    modifier = copy.modifiers.new(MODIFIER_NAME, 'ARMATURE')
    modifier.object = rig
    modifier.use_vertex_groups = True
    modifier.use_bone_envelopes = False
    return modifier


def armature_rest_matrices(rig, names):
    """(S, 4, 4) Bone.matrix_local of the bones (names: bone_names) as Blender stores them
    (float32): the rest the baked keys are relative to."""
    out = np.empty((len(names), 4, 4))
    for s, name in enumerate(names):
        out[s] = np.array(rig.data.bones[name].matrix_local)
    return out


def local_pose_matrices(transforms, rest, parents):
    """(S, 4, 4) PoseBone.matrix_basis per bone for the armature-space pose T_s @ rest_s, with
    Blender's parenting (inherit rotation and scale): basis_s = rest_s^-1 T_p^-1 T_s rest_s,
    (T_p the parent's transform; identity for a root)."""
    relative = transforms.copy()
    has_parent = parents >= 0
    relative[has_parent] = np.linalg.inv(transforms[parents[has_parent]]) @ transforms[has_parent]
    return np.linalg.inv(rest) @ relative @ rest


def stage_bake_keys(rig, result, frame_numbers, report=None):
    """Bone keyframes per frame (location, rotation_quaternion), so that the armature alone
    reproduces the animation. keyframe_insert, not Action.fcurves (gone in Blender 5.0)."""
    names, parents, _, motion = armature_bones(result)
    rest = armature_rest_matrices(rig, names)
    pose_bones = [rig.pose.bones[name] for name in names]
    for bone in pose_bones:
        bone.rotation_mode = 'QUATERNION'
    previous = [None] * len(pose_bones)
    for k, frame in enumerate(frame_numbers):
        if report is not None:
            report(k / len(frame_numbers), f"baking frame {frame}")
        basis = local_pose_matrices(result.transforms[k][motion], rest, parents)
        for s, bone in enumerate(pose_bones):
            matrix = Matrix(basis[s].tolist())
            location, rotation, _ = matrix.decompose()
            if previous[s] is not None and previous[s].dot(rotation) < 0:
                rotation.negate()  # the shorter way between keys
            previous[s] = rotation
            bone.location = location
            bone.rotation_quaternion = rotation
            bone.keyframe_insert("location", frame=frame, group=bone.name)
            bone.keyframe_insert("rotation_quaternion", frame=frame, group=bone.name)
    action = rig.animation_data.action if rig.animation_data else None
    if action is not None:
        action.name = f"{rig.name}_baked"


def stage_store_summary(objects, computation, job, bones, baked):
    result = computation.result
    for obj in objects:
        summary = obj.meshseg_result
        summary.has_skeleton = True
        summary.skeleton_segments = result.num_segments
        summary.num_bones = bones
        summary.error_percent = result.error_percent
        summary.max_error_percent = result.max_error_percent
        summary.articulated = result.articulated
        summary.skeleton_seconds = computation.seconds
        summary.frame_start, summary.frame_end = job.frame_numbers[0], job.frame_numbers[-1]
        summary.baked = baked
        summary.skeleton_warnings = "; ".join(result.warnings)


def apply_rig(context, source, job, computation):
    """Everything is computed; now write: previous rig out, armature, bones, copy, weights,
    segmentation, modifier, keys, summary. Returns (rig, copy)."""
    result = computation.result
    if source.type != 'MESH' or len(source.data.vertices) != len(job.mesh.V) \
            or len(source.data.polygons) != job.mesh.num_polygons:
        raise mesh_io.MeshInputError(f"'{source.name}' changed while it was being rigged; run again")
    remove_previous_rig(source)
    rig = stage_create_armature_object(context, source)
    stage_build_bones(context, rig, result, job.connect_bones)
    copy = stage_create_rigged_copy(context, source, rig, job)
    stage_write_weights(copy, computation)
    stage_write_segmentation(copy, computation)
    stage_add_armature_modifier(copy, rig)
    if job.bake_keys:
        stage_bake_keys(rig, result, job.frame_numbers)
    if job.hide_source:
        source.hide_set(True)
        source.hide_render = True
    stage_store_summary((source, copy), computation, job, len(rig.data.bones), job.bake_keys)
    # The rigged copy becomes the active, selected object (the source may be hidden).
    for other in context.view_layer.objects:
        other.select_set(False)
    copy.select_set(True)
    context.view_layer.objects.active = copy
    context.scene.frame_set(context.scene.frame_current)
    return rig, copy
