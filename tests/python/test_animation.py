"""Animated meshes (issue 5, SPEC 6): sequence input and its errors, extract_skeleton on
procedural animations with known joints (synthetic H, so the numbers do not depend on the
shipped model), progress and cancelling, the CLI, and the shared data when present."""

import json
import os
import threading

import numpy as np
import pytest

from meshseg import _native
from meshseg.__main__ import main
from meshseg.animation import (SkeletonCancelled, extract_skeleton, save_skeleton,
                               skeleton_option_defaults, skeleton_option_help)
from meshseg.animation_io import (as_frames, load_sequence, read_frames, read_mdd, read_pc2,
                                  write_mdd, write_pc2)


def tube(radius=0.5, length=4.0, segments=24, rings=32):
    """Capped tube along z from -length/2 to length/2 (outward, CCW faces)."""
    V, F = [], []
    for k in range(rings + 1):
        z = -length / 2 + length * k / rings
        for j in range(segments):
            phi = 2 * np.pi * j / segments
            V.append((radius * np.cos(phi), radius * np.sin(phi), z))
    for k in range(rings):
        for j in range(segments):
            a, b = k * segments + j, k * segments + (j + 1) % segments
            c, d = a + segments, b + segments
            F += [(a, b, d), (a, d, c)]
    bottom, top = len(V), len(V) + 1
    V += [(0, 0, -length / 2), (0, 0, length / 2)]
    last = rings * segments
    for j in range(segments):
        n = (j + 1) % segments
        F.append((bottom, n, j))
        F.append((top, last + j, last + n))
    return np.array(V, float), np.array(F, np.int32)


def rotate_x(P, centre, angle):
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    return (P - centre) @ R.T + centre


def bending_tube(angles):
    V, F = tube()
    frames = []
    for a in angles:
        X = V.copy()
        up = V[:, 2] > 1e-9
        X[up] = rotate_x(V[up], np.zeros(3), a)
        frames.append(X)
    return V, F, np.array(frames)


def two_joint_arm(a1, a2):
    V, F = tube(radius=0.4, length=3.0, rings=30)
    j1, j2 = np.array([0, 0, -0.5]), np.array([0, 0, 0.5])
    frames = []
    for a, b in zip(a1, a2):
        X = V.copy()
        top, mid = V[:, 2] > 0.5 + 1e-9, V[:, 2] > -0.5 + 1e-9
        X[top] = rotate_x(X[top], j2, b)
        X[mid] = rotate_x(X[mid], j1, a)
        frames.append(X)
    return V, F, np.array(frames), [j1, j2]


def ring_H(V, F, zs, width=0.07):
    """Synthetic H: +1 on edges within `width` of a plane z = z_i, -1 elsewhere."""
    E = _native.mesh_edges(V, F)
    mid = 0.5 * (V[E[:, 0], 2] + V[E[:, 1], 2])
    near = np.zeros(len(E), bool)
    for z in zs:
        near |= np.abs(mid - z) < width
    return np.where(near, 1.0, -1.0)


# --- sequence input ---------------------------------------------------------------------------

def test_pc2_and_mdd_round_trip(tmp_path):
    _, _, frames = bending_tube([0.0, 0.5, 1.0])
    write_pc2(tmp_path / "a.pc2", frames)
    write_mdd(tmp_path / "a.mdd", frames)
    for read in (read_pc2, read_mdd):
        got, _ = read(tmp_path / ("a.pc2" if read is read_pc2 else "a.mdd"))
        assert got.shape == frames.shape and got.dtype == np.float64
        assert np.max(np.abs(got - frames)) < 1e-6


@pytest.mark.parametrize("damage, message", [
    (lambda b: b[:20], "truncated"),
    (lambda b: b[:-4], "truncated"),
    (lambda b: b + b"\0\0\0\0", "bytes after"),
    (lambda b: b"POINTCACHE3\0" + b[12:], "not a PC2"),
    (lambda b: b[:12] + (2).to_bytes(4, "little") + b[16:], "version"),
    (lambda b: b[:16] + (-3).to_bytes(4, "little", signed=True) + b[20:], "malformed"),
])
def test_bad_pc2_is_refused(tmp_path, damage, message):
    _, _, frames = bending_tube([0.0, 0.5])
    write_pc2(tmp_path / "a.pc2", frames)
    data = (tmp_path / "a.pc2").read_bytes()
    (tmp_path / "b.pc2").write_bytes(damage(data))
    with pytest.raises(ValueError, match=message):
        read_pc2(tmp_path / "b.pc2")


def test_cache_frames_are_read_in_blocks_and_a_nan_is_named(tmp_path):
    # 37 frames: more than two read blocks, the last one partial; a NaN in the third block.
    _, _, frames = bending_tube(list(np.linspace(0.0, 1.0, 37)))
    K, nv = frames.shape[:2]
    for write, read, name, header, nan in ((write_pc2, read_pc2, "a.pc2", 32, "<f4"),
                                           (write_mdd, read_mdd, "a.mdd", 8 + 4 * K, ">f4")):
        write(tmp_path / name, frames)
        got, _ = read(tmp_path / name)
        assert got.shape == frames.shape and np.max(np.abs(got - frames)) < 1e-6
        data = bytearray((tmp_path / name).read_bytes())
        at = header + 4 * (3 * (35 * nv + 7) + 1)  # frame 35, vertex 7, y
        data[at:at + 4] = np.array([np.nan], dtype=nan).tobytes()
        (tmp_path / name).write_bytes(bytes(data))
        with pytest.raises(ValueError, match="frame 35 vertex 7 has a non-finite"):
            read(tmp_path / name)


def test_bad_mdd_is_refused(tmp_path):
    _, _, frames = bending_tube([0.0, 0.5])
    write_mdd(tmp_path / "a.mdd", frames)
    data = (tmp_path / "a.mdd").read_bytes()
    for damaged, message in [(data[:6], "truncated"), (data[:-1], "truncated"),
                             (data + b"x", "bytes after"),
                             ((0).to_bytes(4, "big") + data[4:], "malformed")]:
        (tmp_path / "b.mdd").write_bytes(damaged)
        with pytest.raises(ValueError, match=message):
            read_mdd(tmp_path / "b.mdd")
    with pytest.raises(ValueError, match="no such"):
        read_mdd(tmp_path / "missing.mdd")


def test_nan_positions_are_refused(tmp_path):
    _, _, frames = bending_tube([0.0, 0.5])
    frames[1, 7, 2] = np.nan
    with pytest.raises(ValueError, match="frame 1 vertex 7"):
        as_frames(frames)
    with pytest.raises(ValueError, match="non-finite"):
        write_pc2(tmp_path / "nan.pc2", frames)  # the writer refuses it too
    from meshseg.animation_io import PC2_HEADER, PC2_MAGIC
    with open(tmp_path / "nan.pc2", "wb") as out:
        out.write(PC2_HEADER.pack(PC2_MAGIC, 1, frames.shape[1], 0.0, 1.0, frames.shape[0]))
        out.write(frames.astype("<f4").tobytes())
    with pytest.raises(ValueError, match="non-finite"):
        read_pc2(tmp_path / "nan.pc2")


def write_obj(path, V, F):
    with open(path, "w") as out:
        for v in V:
            out.write(f"v {v[0]:.9g} {v[1]:.9g} {v[2]:.9g}\n")
        for f in F:
            out.write(f"f {f[0] + 1} {f[1] + 1} {f[2] + 1}\n")


def test_obj_folder_in_natural_order(tmp_path):
    V, F, frames = bending_tube([0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2])
    for k, X in enumerate(frames):
        write_obj(tmp_path / f"frame{k}.obj", X, F)
    F2, got = read_frames(tmp_path)
    assert np.array_equal(F2, F)
    assert np.max(np.abs(got - frames)) < 1e-6  # frame10 after frame9, not after frame1


def test_changing_connectivity_or_vertex_count_is_refused(tmp_path):
    V, F, frames = bending_tube([0.0, 0.5, 1.0])
    write_obj(tmp_path / "f1.obj", frames[0], F)
    write_obj(tmp_path / "f2.obj", frames[1], F[::-1])
    with pytest.raises(ValueError, match="f2.obj.*connectivity"):
        read_frames(tmp_path)
    os.remove(tmp_path / "f2.obj")
    write_obj(tmp_path / "f2.obj", frames[1][:-1], F[F.max(axis=1) < len(V) - 1])
    with pytest.raises(ValueError, match="f2.obj"):
        read_frames(tmp_path)
    with pytest.raises(ValueError, match="frame 1 has 9 vertices"):
        as_frames([np.zeros((10, 3)), np.zeros((9, 3))])
    write_pc2(tmp_path / "small.pc2", frames[:, :-1])
    write_obj(tmp_path / "mesh.obj", V, F)
    with pytest.raises(ValueError, match="vertices"):
        load_sequence(tmp_path / "mesh.obj", tmp_path / "small.pc2")
    with pytest.raises(ValueError, match="vertices per frame"):
        extract_skeleton(F, frames[:, :-1], H=ring_H(V, F, [0]))


def test_single_frame_is_a_static_segmentation():
    V, F, frames = bending_tube([0.0])
    r = extract_skeleton(F, frames[0], H=ring_H(V, F, [0.0]))
    assert r.num_segments == 2 and r.num_joints == 1
    assert r.error_percent < 1e-9 and r.articulated
    assert r.transforms.shape == (1, 2, 4, 4)
    assert np.allclose(r.transforms[0], np.eye(4), atol=1e-9)


# --- extract_skeleton on procedural animations ------------------------------------------------

def test_bending_tube_joint_and_error():
    V, F, frames = bending_tube([0.0, 0.3, 0.6, 0.9, 1.2])
    r = extract_skeleton(F, frames, H=ring_H(V, F, [0.0]))
    assert r.num_segments == 2
    assert r.num_joints == 1
    diagonal = np.linalg.norm(V.max(0) - V.min(0))
    assert np.linalg.norm(r.joints[0]) < 0.02 * diagonal
    # The joint ring stays put in every frame (it does not move in this animation).
    assert np.max(np.linalg.norm(r.joint_tracks[:, 0], axis=1)) < 0.02 * diagonal
    assert r.error_percent < 1.0 and r.articulated
    assert np.allclose(r.weights.sum(axis=1), 1.0)
    assert r.BE.shape == (2, 2) and list(r.P) == [-1, 0]


def test_two_joint_arm_joints_and_error():
    V, F, frames, joints = two_joint_arm([0, 0.4, 0.8, 0.4, -0.3], [0, 0.3, -0.5, 0.9, 0.2])
    r = extract_skeleton(F, frames, H=ring_H(V, F, [-0.5, 0.5]))
    assert r.num_joints == 2 and r.num_segments == 3
    diagonal = np.linalg.norm(V.max(0) - V.min(0))
    for j in joints:
        assert np.min(np.linalg.norm(r.joints - j, axis=1)) < 0.02 * diagonal
    assert r.error_percent < 1.0
    # Bones: one per segment, non-zero, a single root, parents form a tree.
    lengths = np.linalg.norm(r.bone_tails - r.bone_heads, axis=1)
    assert np.all(lengths > 0.005 * diagonal)
    assert list(r.bone_parents).count(-1) == 1
    # The rig reproduces the frames: linear blend skinning of the reference positions.
    skinned = r.skin(frames[0])
    rms = np.sqrt(np.mean(np.sum((skinned - frames) ** 2, axis=2))) / diagonal * 100
    assert abs(rms - r.error_percent) < 1e-6
    with pytest.raises(ValueError, match="positions"):
        r.skin(frames[0][:5])
    # Pose matrices: rest matrix moved by the frame's transform; y axis along the bone.
    M = r.rest_matrices()
    assert M is r.bone_rest_matrices and M.shape == (3, 4, 4)  # from C++, as is
    assert np.allclose(M[:, :3, 1], (r.bone_tails - r.bone_heads) / lengths[:, None])
    assert np.allclose(M[:, :3, 2], r.bone_z_axes) and np.allclose(M[:, :3, 3], r.bone_heads)
    assert np.allclose(M[:, :3, 0], np.cross(M[:, :3, 1], M[:, :3, 2]))
    assert np.allclose(M[:, 3], [0, 0, 0, 1])
    heads, tails = r.bone_positions(3)
    assert np.allclose(r.pose_matrices(3)[:, :3, 3], heads)


def smoothly_bending_tube(angles, twists, band=0.25):
    """The tube skinned to two parts with a smooth blend over |z| < band (no crease at the
    joint, like the shared cylinder): the top part bends about x and twists about z at 0."""
    V, F = tube()
    t = np.clip((V[:, 2] + band) / (2 * band), 0.0, 1.0)
    w = (t * t * (3 - 2 * t))[:, None]
    frames = []
    for a, b in zip(angles, twists):
        c, s = np.cos(b), np.sin(b)
        twisted = V @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]).T
        frames.append((1 - w) * V + w * rotate_x(twisted, np.zeros(3), a))
    return V, F, np.array(frames)


def test_joint_without_a_boundary_is_found_by_motion():
    V, F, frames = smoothly_bending_tube([0.0, 0.4, 0.8, 0.2, -0.6], [0.0, 0.5, -0.3, 0.9, 0.4])
    diagonal = np.linalg.norm(V.max(0) - V.min(0))
    no_boundary = -np.ones(len(_native.mesh_edges(V, F)))
    r = extract_skeleton(F, frames, H=no_boundary)
    assert r.num_motion_cuts == 1 and r.num_segments == 2 and r.num_joints == 1
    assert np.linalg.norm(r.joints[0]) < 0.03 * diagonal
    assert len(r.motion_loops) == 1 and len(r.motion_loops[0]) >= 24
    assert r.articulated and r.error_percent < 1.0
    assert 0.9 < r.min_volume_ratio <= r.max_volume_ratio < 1.1
    assert r.summary()["num_motion_cuts"] == 1
    # Motion cuts are not an option (their tolerances are constants of the C++ stage).
    with pytest.raises(ValueError, match="unknown extract_skeleton option 'split_tolerance'"):
        extract_skeleton(F, frames, H=no_boundary, split_tolerance=0.0)


def test_refined_rig_weights_keep_their_shapes_and_the_joints():
    """The refined rig (default): weights (#V, S) float64, up to 4 per vertex, non-negative,
    summing to 1; transforms (K, S, 4, 4) rigid; each child's head goes where its parent's
    transform takes it (within 0.6% of the diagonal in every frame). refine_rig=False gives the segmentation's rig (at most 2 weights)."""
    V, F, frames, _ = two_joint_arm([0, 0.4, 0.8, 0.4, -0.3], [0, 0.3, -0.5, 0.9, 0.2])
    H = ring_H(V, F, [-0.5, 0.5])
    r = extract_skeleton(F, frames, H=H)
    plain = extract_skeleton(F, frames, H=H, refine_rig=False)
    K, S = len(frames), r.num_segments
    for result in (r, plain):
        assert result.weights.shape == (len(V), S) and result.weights.dtype == np.float64
        assert result.transforms.shape == (K, S, 4, 4)
        assert np.all(result.weights >= 0) and np.allclose(result.weights.sum(axis=1), 1.0)
        R = result.transforms[:, :, :3, :3]
        assert np.allclose(R @ np.swapaxes(R, 2, 3), np.eye(3), atol=1e-9)
    assert np.count_nonzero(r.weights, axis=1).max() <= 4
    assert np.count_nonzero(plain.weights, axis=1).max() <= 2
    assert r.error_percent <= plain.error_percent
    assert r.rig_refined and not plain.rig_refined and r.summary()["rig_refined"] is True
    diagonal = np.linalg.norm(V.max(0) - V.min(0))
    for child, parent in enumerate(r.bone_parents):
        if parent < 0:
            continue
        head = np.append(r.bone_heads[child], 1.0)
        gap = (r.transforms[:, child] - r.transforms[:, parent]) @ head
        assert np.linalg.norm(gap[:, :3], axis=1).max() <= 0.006 * diagonal + 1e-12
    # The skinning the result reports is the one of its arrays.
    rms = np.sqrt(np.mean(np.sum((r.skin(frames[0]) - frames) ** 2, axis=2))) / diagonal * 100
    assert abs(rms - r.error_percent) < 1e-6


def test_skeleton_options_and_their_help():
    defaults = skeleton_option_defaults()
    assert defaults == {"rigid_tolerance": 0.004, "blend_width": 0.03, "refine_weights": True,
                        "refine_rig": True, "up_axis": 2, "chain_cuts": True,
                        "max_chain_bones": 4, "root_bone": True}
    help_lines = skeleton_option_help()
    assert set(help_lines) == set(defaults)
    for name, line in help_lines.items():
        assert "default" in line and "\n" not in line, name
    V, F, frames = bending_tube([0.0, 0.4, 0.8])
    H = ring_H(V, F, [0.0])
    r = extract_skeleton(F, frames, H=H)
    geometric = extract_skeleton(F, frames, H=H, refine_weights=False, blend_width=0.05,
                                 refine_rig=False)
    assert geometric.error_percent > r.error_percent
    assert geometric.options["blend_width"] == 0.05 and r.options["refine_weights"] is True
    with pytest.raises(ValueError, match="blend_width"):
        extract_skeleton(F, frames, H=H, blend_width=0.0)
    with pytest.raises(ValueError, match="rigid_tolerance"):
        extract_skeleton(F, frames, H=H, rigid_tolerance=-1.0)


def test_root_bone_option_adds_a_non_deforming_root_that_changes_no_bone(tmp_path):
    V, F, frames = bending_tube([0.0, 0.4, 0.8])
    H = ring_H(V, F, [0.0])
    r = extract_skeleton(F, frames, H=H)  # root_bone on by default
    plain = extract_skeleton(F, frames, H=H, root_bone=False)
    assert r.options["root_bone"] is True and plain.options["root_bone"] is False
    assert plain.num_root_bones == 0 and r.num_root_bones == 1
    assert r.root_bone_names == ["root"] and r.root_bone_samples_outside == 0
    child = int(r.root_bone_children[0])
    assert r.bone_parents[child] == -1 and child == r.roots[0]
    assert r.bone_names[child] == "body" and plain.bone_names[child] == "root"
    # It starts at the volume centre; every deforming bone, weight and key as without it.
    assert np.allclose(r.root_bone_heads[0], r.volume_centres[0])
    assert r.num_bones == plain.num_bones
    for name in ("weights", "bone_heads", "bone_tails", "bone_rest_matrices", "transforms",
                 "bone_parents"):
        assert np.array_equal(getattr(r, name), getattr(plain, name)), name
    assert r.error_percent == plain.error_percent
    # Keyed with the bone it carries: that bone's motion relative to it is the identity.
    keys = r.root_bone_transforms()
    assert keys.shape == (len(frames), 1, 4, 4)
    assert np.array_equal(keys[:, 0], r.transforms[:, child])
    rest = r.root_bone_rest_matrices[0]
    assert np.allclose(rest[:3, 3], r.root_bone_heads[0])
    y = r.root_bone_tails[0] - r.root_bone_heads[0]
    assert np.allclose(rest[:3, 1], y / np.linalg.norm(y))
    # Saved beside the bones.
    json_path, npz_path = save_skeleton(r, str(tmp_path / "rig"))
    with open(json_path) as f:
        saved = json.load(f)
    assert saved["root_bones"][0]["name"] == "root" and saved["root_bones"][0]["child"] == child
    assert saved["root_bones"][0]["deform"] is False
    assert np.array_equal(np.load(npz_path)["root_bone_children"], r.root_bone_children)


def test_step_uses_every_nth_frame_and_the_reference():
    V, F, frames = bending_tube([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
    r = extract_skeleton(F, frames, H=ring_H(V, F, [0.0]), step=4, reference_frame=1)
    assert list(r.frames_used) == [0, 1, 4]
    assert r.reference_frame == 1
    with pytest.raises(ValueError, match="step"):
        extract_skeleton(F, frames, step=0)
    with pytest.raises(ValueError, match="reference_frame"):
        extract_skeleton(F, frames, reference_frame=6)
    with pytest.raises(ValueError, match="unknown extract_skeleton option 'tresh'"):
        extract_skeleton(F, frames, tresh=0.2)
    with pytest.raises(ValueError, match="H must have"):
        extract_skeleton(F, frames, H=np.zeros(5))


def test_with_the_shipped_model_it_runs_and_is_consistent():
    # No numbers that depend on the (provisional) model: only the structure of the result.
    V, F, frames = bending_tube([0.0, 0.5, 1.0, 1.5])
    calls = []
    r = extract_skeleton(F, frames, progress=lambda f, m: calls.append((f, m)), frames_per_call=1)
    assert r.num_segments >= 1 and len(r.bone_heads) == r.num_segments
    assert r.C_frames.shape == (4, r.num_joints + r.num_segments, 3)
    assert np.allclose(r.weights.sum(axis=1), 1.0)
    fractions = [f for f, _ in calls]
    assert fractions == sorted(fractions) and fractions[0] == 0.0 and fractions[-1] == 1.0
    assert len(calls) >= 5  # one report per frame at least


def test_cancel_between_frames():
    V, F, frames = bending_tube([0.0, 0.5, 1.0, 1.5])
    event = threading.Event()
    event.set()
    with pytest.raises(SkeletonCancelled):
        extract_skeleton(F, frames, cancel=event)
    seen = []

    def progress(fraction, message):
        seen.append(fraction)
        return fraction < 0.1  # cancel after the first frame

    with pytest.raises(SkeletonCancelled):
        extract_skeleton(F, frames, progress=progress, frames_per_call=1)
    assert 0 < len(seen) < 5


# --- output and command line ------------------------------------------------------------------

def test_save_and_cli(tmp_path, capsys):
    V, F, frames = bending_tube([0.0, 0.4, 0.8])
    r = extract_skeleton(F, frames, H=ring_H(V, F, [0.0]))
    json_path, npz_path = save_skeleton(r, str(tmp_path / "tube"))
    data = json.load(open(json_path))
    assert data["num_joints"] == 1 and len(data["bones"]) == 2
    assert {"head", "tail", "parent", "segment", "z_axis"} <= set(data["bones"][0])
    arrays = np.load(npz_path)
    assert arrays["weights"].shape == (len(V), 2)
    assert arrays["transforms"].shape == (3, 2, 4, 4)
    assert arrays["joint_tracks"].shape == (3, 1, 3)

    write_obj(tmp_path / "tube.obj", frames[0], F)
    write_pc2(tmp_path / "tube.pc2", frames)
    assert main(["skeleton", str(tmp_path / "tube.obj"), "--frames", str(tmp_path / "tube.pc2"),
                 "--quiet", "-o", str(tmp_path / "out")]) == 0
    assert os.path.exists(tmp_path / "out.json") and os.path.exists(tmp_path / "out.npz")
    assert "segments" in capsys.readouterr().out
    # A cache of another mesh is an error message and exit code 1, not a traceback.
    write_pc2(tmp_path / "bad.pc2", frames[:, :10])
    assert main(["skeleton", str(tmp_path / "tube.obj"), "--frames", str(tmp_path / "bad.pc2"),
                 "--quiet", "-o", str(tmp_path / "bad")]) == 1
    assert "vertices" in capsys.readouterr().err


# --- shared data ------------------------------------------------------------------------------

def test_shared_cylinder_gt_rig(shared_data):
    import glob

    from meshseg.animation_io import read_mesh_frames
    from meshseg.mesh import load_mesh

    directory = os.path.join(shared_data, "animations", "cylinder-gt-rig")
    if not os.path.isdir(directory):
        pytest.skip("no cylinder-gt-rig in the shared data")
    rest = os.path.join(directory, "cylinder.obj")
    poses = sorted(glob.glob(os.path.join(directory, "poses-*", "*.obj")))
    F, frames = read_mesh_frames([rest] + poses, load_mesh(rest).F)
    r = extract_skeleton(F, frames)
    assert r.transforms.shape[:2] == (len(frames), r.num_segments)
    assert np.allclose(r.weights.sum(axis=1), 1.0)
    assert np.all(np.linalg.norm(r.bone_tails - r.bone_heads, axis=1) > 0)


def test_shared_cat_poses_rig_reproduces_the_poses(shared_data):
    """cat-poses' body halves do not turn about common points: a rig holding every joint there
    errs by about 1% of the diagonal (12% at worst); the rig stage must keep the released one,
    below Dem Bones' 0.60% RMS at the same bone count (bench/run_rig_quality.py)."""
    from meshseg.animation_io import load_sequence

    directory = os.path.join(shared_data, "animations", "cat-poses")
    if not os.path.isdir(directory):
        pytest.skip("no cat-poses in the shared data")
    F, frames = load_sequence(os.path.join(directory, "cat-poses.obj"),
                              os.path.join(directory, "cat-poses.pc2"))
    r = extract_skeleton(F, frames)
    assert r.error_percent < 0.6
    assert r.max_error_percent < 6.0
