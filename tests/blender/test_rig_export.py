"""The rig leaves Blender the way animators take it: the armature and the rigged copy exported
with their baked animation (FBX; glTF), imported into an empty scene, replay the source
animation within 1.2 times the error Extract Skeleton reported (RMS over vertices and frames, %
of the bounding-box diagonal)."""

import os
import subprocess

import bpy
import numpy as np
import pytest
from mathutils.kdtree import KDTree

from addon_helpers import ROOT, SAMPLES, addon_names, blender_command, empty_scene, open_sample, snapshot
from skeleton_helpers import evaluated_positions, extract

pytestmark = pytest.mark.usefixtures("meshseg_addon")

FRAMES = list(range(1, 25))  # the sample's whole animation


def world_positions(obj, frames):
    matrix = np.array(obj.matrix_world)
    return np.array([evaluated_positions(obj, f) @ matrix[:3, :3].T + matrix[:3, 3] for f in frames])


@pytest.fixture(scope="module")
def rigged_arm(tmp_path_factory):
    """The waving arm rigged over its 24 frames, exported to FBX and glTF: (reported RMS %,
    source world positions per frame, bbox diagonal, {format: path})."""
    import addon_utils
    export_rig = addon_names("meshseg.blender.rig_export", "export_rig")

    for operator, module in (("IMPORT_SCENE_OT_fbx", "io_scene_fbx"), ("IMPORT_SCENE_OT_gltf", "io_scene_gltf2")):
        if not hasattr(bpy.types, operator):  # bundled and on by default; a bare set-up may lack it
            addon_utils.enable(module, default_set=False)
    out = tmp_path_factory.mktemp("export")
    source = open_sample("waving_arm")
    assert extract(frame_start=FRAMES[0], frame_end=FRAMES[-1]) == {'FINISHED'}
    reported = source.meshseg_result.error_percent
    positions = world_positions(source, FRAMES)
    diagonal = np.linalg.norm(np.ptp(positions[0], axis=0))
    before = snapshot()
    selection = [o.name for o in bpy.context.view_layer.objects if o.select_get()]
    paths = {}
    for extension in (".fbx", ".glb"):
        paths[extension] = str(out / f"arm{extension}")
        export_rig(bpy.context, source, paths[extension])
        assert os.path.getsize(paths[extension]) > 10000
    # Exporting changes nothing, not even the selection.
    assert snapshot() == before
    assert [o.name for o in bpy.context.view_layer.objects if o.select_get()] == selection
    return reported, positions, diagonal, paths


def replay_error(positions, diagonal):
    """RMS % of the imported mesh's animation against the source's, vertices matched by their
    rest (first frame) position: an exporter may reorder or split vertices."""
    disconnect_bones = addon_names("meshseg.blender.rig_export", "disconnect_bones")

    armatures = [o for o in bpy.data.objects if o.type == 'ARMATURE']
    # The glTF importer of Blender 4.x draws bones with a mesh of its own (a custom shape).
    shapes = {bone.custom_shape for a in armatures for bone in a.pose.bones if bone.custom_shape}
    meshes = [o for o in bpy.data.objects if o.type == 'MESH' and o not in shapes]
    assert len(meshes) == 1 and len(armatures) == 1, [o.name for o in bpy.data.objects]
    disconnect_bones(bpy.context, armatures[0])
    imported = world_positions(meshes[0], FRAMES)
    tree = KDTree(imported.shape[1])
    for index, point in enumerate(imported[0]):
        tree.insert(point, index)
    tree.balance()
    found = [tree.find(point) for point in positions[0]]
    assert max(distance for _, _, distance in found) < 1e-5 * diagonal  # a true correspondence
    match = np.array([index for _, index, _ in found])
    per_frame = np.sqrt(np.mean(np.sum((imported[:, match] - positions) ** 2, axis=-1), axis=1))
    return 100.0 * np.sqrt(np.mean(per_frame ** 2)) / diagonal, imported[:, match]


def test_fbx_round_trip_replays_the_animation(rigged_arm):
    reported, positions, diagonal, paths = rigged_arm
    empty_scene()
    assert bpy.ops.import_scene.fbx(filepath=paths[".fbx"]) == {'FINISHED'}
    error, imported = replay_error(positions, diagonal)
    print(f"FBX replay: {error:.4f}% RMS, reported {reported:.4f}%")
    assert error <= 1.2 * reported
    # It is the animation, not the rest pose: the arm moves a lot more than the error.
    moved = 100.0 * np.sqrt(np.mean(np.sum((positions - positions[:1]) ** 2, axis=-1))) / diagonal
    assert moved > 20 * reported


def test_gltf_round_trip_replays_the_animation(rigged_arm, monkeypatch):
    reported, positions, diagonal, paths = rigged_arm
    empty_scene()
    if bpy.app.version < (4, 0, 0) and "bool" not in vars(np):  # (hasattr warns in NumPy 1.24+)
        # Blender 3.4's glTF importer uses np.bool, which NumPy 1.24 removed (Debian 12 pairs
        # them); the alias is what that code meant. Later importers do not need it.
        monkeypatch.setattr(np, "bool", bool, raising=False)
    assert bpy.ops.import_scene.gltf(filepath=paths[".glb"]) == {'FINISHED'}
    error, _ = replay_error(positions, diagonal)
    print(f"glTF replay: {error:.4f}% RMS, reported {reported:.4f}%")
    assert error <= 1.2 * reported


def test_rig_animation_script_exports(tmp_path):
    """scripts/rig_animation.py --export writes each file; a wrong extension is refused first."""
    script = os.path.join(ROOT, "scripts", "rig_animation.py")
    blend = os.path.join(SAMPLES, "bending_tube.blend")
    command = blender_command("--factory-startup", blend, "--python-exit-code", "1",
               "--python", script, "--", "--object", "tube", "--frames", "1-13", "--step", "4",
               "--out", str(tmp_path / "out.blend"))
    run = subprocess.run(command + ["--export", str(tmp_path / "tube.fbx"), "--export",
                                    str(tmp_path / "tube.glb")],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "exported FBX" in run.stdout and "exported glTF" in run.stdout
    assert (tmp_path / "tube.fbx").stat().st_size > 10000 and (tmp_path / "tube.glb").stat().st_size > 10000
    run = subprocess.run(command + ["--export", str(tmp_path / "tube.obj")], capture_output=True,
                         text=True, timeout=300)
    assert run.returncode != 0 and "must end in .fbx, .glb or .gltf" in run.stdout + run.stderr
