"""Make the Blender samples in blend_samples/ (our own procedural shapes, no third-party data).

    blender -b --factory-startup --python scripts/make_blend_samples.py [-- --out DIR]

Deterministic geometry (no randomness; the same Blender gives the same vertices). Each animated
sample is an articulated body without an armature: rigid parts turning about joints, skinned
with weights that blend only near the joints, baked into one shape key per frame (keyed 1 on its
frame and 0 on the neighbours, linear, so the animation is self-contained and exact on integer
frames). The skeletons used to pose them are not saved: finding them is the add-on's job.

- bending_tube.blend   "tube": a capped tube of quads (n-gon caps), one joint bending +-70 deg.
- waving_arm.blend     "arm": upper arm, forearm, hand with four fingers and a thumb; waves.
- walking_quadruped.blend "quadruped": body, neck, head, tail (3 parts), four two-part legs;
  a walk cycle in place.
- static_teddy.blend   "teddy": body, head, ears, arms, legs; no animation.
"""

import argparse
import os
import sys

import bmesh
import bpy
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FRAMES = 24


# ---- bones and skinning (numpy) -----------------------------------------------------------

class Bone:
    def __init__(self, name, head, tail, parent=None, radius=(0.1, 0.1)):
        self.name, self.parent = name, parent
        self.head, self.tail = np.array(head, float), np.array(tail, float)
        self.radius = radius


def rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    x, y, z = axis
    c, s, C = np.cos(angle), np.sin(angle), 1 - np.cos(angle)
    return np.array([[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
                     [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
                     [z * x * C - y * s, z * y * C + x * s, c + z * z * C]])


def about(point, R):
    """4x4 rotation R about `point`."""
    M = np.eye(4)
    M[:3, :3] = R
    M[:3, 3] = point - R @ point
    return M


def skin_weights(V, bones, blend):
    """#V by #B: softmax of minus the distance to each bone's capsule surface over `blend`, so a
    vertex belongs to its nearest part and blends only within ~blend of a joint."""
    gaps = []
    for b in bones:
        axis = b.tail - b.head
        t = np.clip((V - b.head) @ axis / (axis @ axis), 0.0, 1.0)
        nearest = b.head + t[:, None] * axis
        radius = b.radius[0] + t * (b.radius[1] - b.radius[0])
        gaps.append(np.linalg.norm(V - nearest, axis=1) - radius)
    gaps = np.array(gaps).T
    w = np.exp(-(gaps - gaps.min(axis=1, keepdims=True)) / blend)
    return w / w.sum(axis=1, keepdims=True)


def pose_vertices(V, bones, weights, rotations, root=np.eye(4)):
    """Linear blend skinning. rotations: bone name -> 3x3 rotation about its head, in the rest
    frame (the parent's motion is composed on top)."""
    by_name, world = {b.name: b for b in bones}, {}

    def transform(b):
        if b.name not in world:
            parent = transform(by_name[b.parent]) if b.parent else root
            world[b.name] = parent @ about(b.head, rotations.get(b.name, np.eye(3)))
        return world[b.name]

    Vh = np.column_stack([V, np.ones(len(V))])
    out = np.zeros_like(V)
    for k, b in enumerate(bones):
        out += weights[:, k:k + 1] * (Vh @ transform(b).T)[:, :3]
    return out


# ---- Blender helpers ----------------------------------------------------------------------

def metaball_mesh(name, bones, resolution, stations=10, threshold=0.6):
    """A closed quad mesh around the bones: metaball balls along each bone (tapering with its
    radii), polygonised by Blender, then remeshed. Ball radius is scaled so the surface lies
    near the given radius."""
    ball = bpy.data.metaballs.new(name)
    ball.resolution = resolution
    ball.threshold = threshold
    obj = bpy.data.objects.new(name + "_metaball", ball)
    bpy.context.scene.collection.objects.link(obj)
    for b in bones:
        for t in np.linspace(0.0, 1.0, stations):
            element = ball.elements.new(type='BALL')
            element.co = b.head + t * (b.tail - b.head)
            element.radius = 1.35 * (b.radius[0] + t * (b.radius[1] - b.radius[0]))
            element.stiffness = 2.0
    blobby = bpy.data.meshes.new_from_object(obj.evaluated_get(bpy.context.evaluated_depsgraph_get()))
    bpy.data.objects.remove(obj)
    bpy.data.metaballs.remove(ball)
    # Polygonised metaballs carry sliver faces (edges 100x shorter than the median); a voxel
    # remesh of the same surface gives even quads, as a modeller's mesh would have.
    temporary = bpy.data.objects.new(name + "_blobby", blobby)
    bpy.context.scene.collection.objects.link(temporary)
    remesh = temporary.modifiers.new("remesh", 'REMESH')
    remesh.mode, remesh.voxel_size, remesh.adaptivity = 'VOXEL', resolution, 0.0
    mesh = bpy.data.meshes.new_from_object(temporary.evaluated_get(bpy.context.evaluated_depsgraph_get()))
    bpy.data.objects.remove(temporary)
    bpy.data.meshes.remove(blobby)
    mesh.name = name
    bm = bmesh.new()
    bm.from_mesh(mesh)
    for _ in range(3):  # relax the voxel staircase a little
        bmesh.ops.smooth_vert(bm, verts=bm.verts, factor=0.5, use_axis_x=True, use_axis_y=True,
                              use_axis_z=True)
    bm.to_mesh(mesh)
    bm.free()
    return mesh


def check_closed_manifold(mesh):
    bm = bmesh.new()
    bm.from_mesh(mesh)
    bad = sum(1 for e in bm.edges if not e.is_manifold) + sum(1 for v in bm.verts if not v.is_manifold)
    bm.free()
    if bad:
        raise RuntimeError(f"{mesh.name}: {bad} non-manifold elements")


def vertices_of(mesh):
    V = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", V)
    return V.reshape(-1, 3)


def add_object(mesh, location=(0, 0, 0)):
    obj = bpy.data.objects.new(mesh.name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = location
    for polygon in mesh.polygons:
        polygon.use_smooth = True
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    return obj


def bake_shape_keys(obj, frames):
    """frames: list of #V by 3 positions, one per scene frame 1..K. Key k is 1 on frame k and 0
    on frames k-1 and k+1 (linear), so frame k shows frames[k-1] exactly."""
    obj.shape_key_add(name="Basis", from_mix=False)
    for k, positions in enumerate(frames, start=1):
        key = obj.shape_key_add(name=f"frame_{k:03d}", from_mix=False)
        key.data.foreach_set("co", positions.astype(np.float32).ravel())
        for frame, value in ((k - 1, 0.0), (k, 1.0), (k + 1, 0.0)):
            key.value = value
            key.keyframe_insert("value", frame=frame)
    for fcurve in obj.data.shape_keys.animation_data.action.fcurves:
        for point in fcurve.keyframe_points:
            point.interpolation = 'LINEAR'
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end, scene.frame_current = 1, len(frames), 1


def add_camera(points, direction=(1.0, -1.6, 0.7)):
    """A camera looking along -direction at the centre of `points` (every frame's vertices, in
    world space), far enough that their bounding sphere fits the 4:3 frame."""
    points = np.asarray(points).reshape(-1, 3)
    low, high = points.min(axis=0), points.max(axis=0)
    centre, radius = (low + high) / 2, np.linalg.norm(high - low) / 2
    direction = np.asarray(direction, float) / np.linalg.norm(direction)
    data = bpy.data.cameras.new("Camera")
    camera = bpy.data.objects.new("Camera", data)
    bpy.context.scene.collection.objects.link(camera)
    half_angle = np.arctan(data.sensor_width * 0.75 / 2 / data.lens)  # vertical, 4:3
    camera.location = centre + 1.05 * radius / np.sin(half_angle) * direction
    target = bpy.data.objects.new("CameraTarget", None)
    bpy.context.scene.collection.objects.link(target)
    target.location = centre
    camera.constraints.new('TRACK_TO').target = target
    bpy.context.scene.camera = camera


def new_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = 24
    scene.render.resolution_x, scene.render.resolution_y = 960, 720


def save(path):
    bpy.context.preferences.filepaths.save_version = 0  # no .blend1 backups next to the samples
    bpy.ops.wm.save_as_mainfile(filepath=path, compress=True)
    print(f"wrote {os.path.relpath(path, ROOT)} ({os.path.getsize(path) / 1e6:.2f} MB)")


# ---- the samples --------------------------------------------------------------------------

def tube_mesh(rings=100, around=32, length=4.0, radius=0.35):
    """A tube of quads along z, closed by two n-gons."""
    z = np.linspace(0.0, length, rings)
    angle = 2 * np.pi * np.arange(around) / around
    V = np.array([(radius * np.cos(a), radius * np.sin(a), h) for h in z for a in angle])
    faces = [(i * around + k, i * around + (k + 1) % around, (i + 1) * around + (k + 1) % around,
              (i + 1) * around + k) for i in range(rings - 1) for k in range(around)]
    faces += [tuple(range(around))[::-1], tuple(range((rings - 1) * around, rings * around))]
    mesh = bpy.data.meshes.new("tube")
    mesh.from_pydata(V.tolist(), [], faces)
    mesh.update()
    return mesh


def bending_tube(out):
    new_scene()
    mesh = tube_mesh()
    bones = [Bone("lower", (0, 0, 0), (0, 0, 2), radius=(0.35, 0.35)),
             Bone("upper", (0, 0, 2), (0, 0, 4), "lower", radius=(0.35, 0.35))]
    V = vertices_of(mesh)
    weights = skin_weights(V, bones, blend=0.12)
    frames = [pose_vertices(V, bones, weights,
                            {"upper": rotation((1, 0, 0), np.radians(70) * np.cos(2 * np.pi * f / FRAMES))})
              for f in range(FRAMES)]
    obj = add_object(mesh)
    bake_shape_keys(obj, frames)
    add_camera(frames, direction=(1.0, 0.2, 0.25))
    check_closed_manifold(mesh)
    save(os.path.join(out, "bending_tube.blend"))


def arm_bones():
    bones = [Bone("upper_arm", (0, 0, 0), (1.0, 0, 0), radius=(0.16, 0.12)),
             Bone("forearm", (1.0, 0, 0), (1.85, 0, 0), "upper_arm", radius=(0.11, 0.08)),
             Bone("palm", (1.85, 0, 0), (2.2, 0, 0), "forearm", radius=(0.09, 0.1))]
    for k, y in enumerate((-0.09, -0.03, 0.03, 0.09)):
        length = (0.22, 0.26, 0.25, 0.19)[k]
        bones.append(Bone(f"finger_{k + 1}", (2.2, y, 0), (2.2 + length, y * 1.15, 0), "palm",
                          radius=(0.032, 0.026)))
    bones.append(Bone("thumb", (1.95, -0.09, 0), (2.12, -0.24, 0.02), "palm", radius=(0.036, 0.03)))
    return bones


def waving_arm(out):
    new_scene()
    bones = arm_bones()
    mesh = metaball_mesh("arm", bones, resolution=0.02)
    V = vertices_of(mesh)
    weights = skin_weights(V, bones, blend=0.02)
    frames = []
    for f in range(FRAMES):
        phase = 2 * np.pi * f / FRAMES
        rotations = {
            "upper_arm": rotation((0, -1, 0), np.radians(35)),       # raised
            "forearm": rotation((0, -1, 0), np.radians(55 + 25 * np.sin(phase))),  # waving
            "palm": rotation((0, 0, 1), np.radians(25 * np.sin(phase + 0.6))),
        }
        for k in range(4):
            rotations[f"finger_{k + 1}"] = rotation((0, -1, 0), np.radians(12 + 12 * np.sin(phase + k)))
        rotations["thumb"] = rotation((1, 0, 0), np.radians(15 * np.sin(phase)))
        frames.append(pose_vertices(V, bones, weights, rotations))
    obj = add_object(mesh)
    bake_shape_keys(obj, frames)
    add_camera(frames, direction=(0.3, -1.0, 0.3))
    check_closed_manifold(mesh)
    save(os.path.join(out, "waving_arm.blend"))


def quadruped_bones():
    bones = [Bone("body", (-0.8, 0, 0), (0.8, 0, 0), radius=(0.32, 0.34)),
             Bone("neck", (0.8, 0, 0.1), (1.15, 0, 0.5), "body", radius=(0.17, 0.13)),
             Bone("head", (1.15, 0, 0.5), (1.55, 0, 0.42), "neck", radius=(0.19, 0.12)),
             Bone("tail_1", (-0.85, 0, 0.1), (-1.2, 0, 0.3), "body", radius=(0.07, 0.06)),
             Bone("tail_2", (-1.2, 0, 0.3), (-1.5, 0, 0.45), "tail_1", radius=(0.06, 0.05)),
             Bone("tail_3", (-1.5, 0, 0.45), (-1.75, 0, 0.5), "tail_2", radius=(0.05, 0.035))]
    for side, y in (("l", 0.2), ("r", -0.2)):
        for end, x in (("front", 0.55), ("hind", -0.55)):
            bones.append(Bone(f"thigh_{end}_{side}", (x, y, -0.15), (x, y, -0.6), "body", radius=(0.12, 0.09)))
            bones.append(Bone(f"shin_{end}_{side}", (x, y, -0.6), (x + 0.04, y, -1.05),
                              f"thigh_{end}_{side}", radius=(0.08, 0.065)))
    return bones


def walking_quadruped(out):
    new_scene()
    bones = quadruped_bones()
    mesh = metaball_mesh("quadruped", bones, resolution=0.035)
    V = vertices_of(mesh)
    weights = skin_weights(V, bones, blend=0.03)
    frames = []
    for f in range(FRAMES):
        phase = 2 * np.pi * f / FRAMES
        rotations = {"head": rotation((0, 1, 0), np.radians(10 * np.sin(2 * phase))),
                     "neck": rotation((0, 1, 0), np.radians(6 * np.sin(2 * phase + 1))),
                     "tail_1": rotation((0, 0, 1), np.radians(20 * np.sin(phase))),
                     "tail_2": rotation((0, 0, 1), np.radians(20 * np.sin(phase - 0.7))),
                     "tail_3": rotation((0, 0, 1), np.radians(20 * np.sin(phase - 1.4)))}
        # Diagonal pairs swing together (a trot); the knee bends while the leg swings forward.
        for end, side, offset in (("front", "l", 0.0), ("hind", "r", 0.0), ("front", "r", np.pi), ("hind", "l", np.pi)):
            swing = np.sin(phase + offset)
            rotations[f"thigh_{end}_{side}"] = rotation((0, 1, 0), np.radians(-25 * swing))
            rotations[f"shin_{end}_{side}"] = rotation((0, 1, 0), np.radians(30 * max(0.0, np.cos(phase + offset))))
        root = np.eye(4)
        root[2, 3] = 0.03 * np.cos(2 * phase)  # body bob
        frames.append(pose_vertices(V, bones, weights, rotations, root))
    obj = add_object(mesh, location=(0, 0, 1.1))
    bake_shape_keys(obj, frames)
    add_camera(np.array(frames) + obj.location)
    check_closed_manifold(mesh)
    save(os.path.join(out, "walking_quadruped.blend"))


def static_teddy(out):
    new_scene()
    bones = [Bone("body", (0, 0, 0), (0, 0, 0.9), radius=(0.42, 0.34)),
             Bone("head", (0, 0, 1.25), (0, 0, 1.45), radius=(0.3, 0.28)),
             Bone("ear_l", (0.22, 0, 1.62), (0.3, 0, 1.72), radius=(0.1, 0.1)),
             Bone("ear_r", (-0.22, 0, 1.62), (-0.3, 0, 1.72), radius=(0.1, 0.1)),
             Bone("arm_l", (0.35, 0, 0.75), (0.85, 0, 0.45), radius=(0.13, 0.11)),
             Bone("arm_r", (-0.35, 0, 0.75), (-0.85, 0, 0.45), radius=(0.13, 0.11)),
             Bone("leg_l", (0.2, 0, -0.15), (0.3, -0.15, -0.7), radius=(0.16, 0.14)),
             Bone("leg_r", (-0.2, 0, -0.15), (-0.3, -0.15, -0.7), radius=(0.16, 0.14))]
    mesh = metaball_mesh("teddy", bones, resolution=0.045)
    obj = add_object(mesh, location=(0, 0, 0.85))
    bpy.context.scene.frame_start = bpy.context.scene.frame_end = 1
    add_camera(vertices_of(mesh) + obj.location, direction=(0.5, -1.6, 0.5))
    check_closed_manifold(mesh)
    save(os.path.join(out, "static_teddy.blend"))


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="make_blend_samples.py")
    parser.add_argument("--out", default=os.path.join(ROOT, "blend_samples"))
    parser.add_argument("--only", nargs="*", help="names of samples to make (default: all)")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    makers = {"bending_tube": bending_tube, "waving_arm": waving_arm,
              "walking_quadruped": walking_quadruped, "static_teddy": static_teddy}
    for name, make in makers.items():
        if not args.only or name in args.only:
            make(args.out)


main()
