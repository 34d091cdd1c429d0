#!/usr/bin/python3
"""Quality of skeleton and rig on the shared animations: true-joint distances, rig error, flags.

Prints one table:

* <model>-gt-rig (cylinder, cheburashka, cow): the sequence is the rest mesh followed by every
  posed mesh of poses-*/ (natural order); for every true joint of the .tgf skeleton, the
  distance to the nearest point of the extracted skeleton (joints, segment nodes and bone
  tails, reference frame = rest mesh) as % of the rest mesh's bounding-box diagonal: mean and
  max; "extra" counts extracted joints that are nobody's nearest joint; "bmean/bmax": the
  same to the nearest bone head or tail of the rig only (the armature the add-on builds, after
  refine_rig; "+rmean/+rmax": with the non-deforming root bones' ends too). Goal (issue 17):
  mean <= 3%, max <= 6%. --joints prints one line per true joint
  (its distance, the nearest skeleton point and the nearest bone end).
* crane, pdance, cat-poses, lion-poses, horse-collapse: segments, joints, rig error (RMS, %
  of the diagonal; goal <= 1.5% on crane and pdance) and the articulated flag (horse-collapse,
  cloth, must be flagged as not articulated).

Every row also gives the cuts made by motion (split_nonrigid_segments), the smallest ratio of
the enclosed volume to the reference frame's (the articulated flag's volume test), the bone
samples (9 per bone) outside the rest mesh before / after place_bones_inside ("out", the
winding number computed here in numpy, independently of the C++ one, after; the C++ count
before; every bone's, the root bones' too), how many bones got a ".L" / ".R" name ("LR") and
"root%": the distance from the root bone (the segment head-tail; the non-deforming root bone
when the rig has one, option root_bone) to the rest mesh's volume centre, % of the diagonal (goal: the
root inside the body near its centre). The centre is the centroid of the signed tetrahedra
over the faces, each hole capped by a fan to its border's centroid; when it lies outside the
mesh (winding number below 0.5: a bent or hollow body), the distance is to the surface point
nearest the centre instead (the inside point nearest it; marked *). With several root bones (several
connected parts), the nearest. --names prints every bone's name.

    /usr/bin/python3 bench/run_skeleton_quality.py [--render DIR] [--only NAME ...]
        [--option name=value ...] [--names] [--joints]

--render writes DIR/<name>.png: three frames with segment colours, bones (heads red, tails
blue) and, for the gt-rig models, the true joints as small black dots.
"""

import argparse
import glob
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, HERE)

from meshseg.cli_options import option_values  # noqa: E402
from meshseg.animation import extract_skeleton  # noqa: E402
from meshseg.animation_io import load_sequence, natural_key, read_mesh_frames  # noqa: E402
from meshseg.mesh import load_mesh  # noqa: E402
from meshseg.polygons import connected_components  # noqa: E402

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "animations")
GT_MODELS = ["cylinder", "cheburashka", "cow"]
SEQUENCES = ["crane", "pdance", "cat-poses", "lion-poses", "horse-collapse"]
VIEWS = {"cylinder": "front", "cheburashka": "front", "cow": "side", "crane": "front",
         "pdance": "front", "cat-poses": "side", "lion-poses": "side", "horse-collapse": "side"}


def read_tgf(path):
    """Joint positions (#joints by 3) and bones (#bones by 2, 0-based) of a .tgf skeleton."""
    joints, bones, section = [], [], 0
    with open(path) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "#":
                section += 1
                continue
            if section == 0:
                joints.append([float(x) for x in parts[1:4]])
            elif section == 1:
                bones.append([int(parts[0]) - 1, int(parts[1]) - 1])
    return np.array(joints), np.array(bones, dtype=int).reshape(-1, 2)


def gt_sequence(model):
    """(F, frames, true joints) of a gt-rig model: rest mesh then every pose."""
    directory = os.path.join(DATA, f"{model}-gt-rig")
    rest = [p for p in glob.glob(os.path.join(directory, "*.obj"))][0]
    mesh = load_mesh(rest)
    poses = sorted(glob.glob(os.path.join(directory, "poses-*", "*.obj")),
                   key=lambda p: natural_key(os.path.relpath(p, directory)))
    F, frames = read_mesh_frames([rest] + poses, mesh.F)
    joints, bones = read_tgf(os.path.join(directory, f"{model}.tgf"))
    return F, frames, joints, bones


def named_sequence(name):
    F, frames = load_sequence(os.path.join(DATA, name, f"{name}.obj"),
                              os.path.join(DATA, name, f"{name}.pc2"))
    if name == "horse-collapse":
        frames = frames[:48]  # the 48-frame sequence
    return F, frames


def skeleton_points(result):
    """Every point of the extracted skeleton in the reference frame: joints, nodes, bone tails."""
    return np.concatenate([result.C, result.bone_tails])


def bone_end_errors(result, true_joints, diagonal, root_bones=False):
    """Distance of every true joint to the nearest bone head or tail of the rig (% of the
    diagonal): the armature an animator gets, without the segment nodes; root_bones: the
    non-deforming root bones' ends too."""
    points = np.concatenate([result.bone_heads, result.bone_tails])
    if root_bones:
        points = np.concatenate([points, result.root_bone_heads, result.root_bone_tails])
    d = np.linalg.norm(true_joints[:, None] - points[None], axis=2)
    return d.min(axis=1) / diagonal * 100


def point_kind(result, i):
    """What skeleton point i (of skeleton_points) is: joint, node or bone tail."""
    J, S = result.num_joints, result.num_segments
    if i < J:
        p, c = result.joint_segments[i]
        return f"joint {i} (seg {p}->{c})"
    if i < J + S:
        return f"node {i - J}"
    return f"tail {i - J - S} ({result.bone_names[i - J - S]})"


def print_joint_rows(result, true_joints, bones, diagonal):
    """One line per true joint: its bone (parent joint -> it), distance, nearest point."""
    points = skeleton_points(result)
    ends = np.concatenate([result.bone_heads, result.bone_tails])
    S = len(result.bone_heads)
    parent = {c: p for p, c in bones}
    for t, x in enumerate(true_joints):
        d = np.linalg.norm(points - x, axis=1) / diagonal * 100
        e = np.linalg.norm(ends - x, axis=1) / diagonal * 100
        i, b = int(np.argmin(d)), int(np.argmin(e))
        end = f"{'head' if b < S else 'tail'} {b % S} ({result.bone_names[b % S]})"
        print(f"    true {t + 1:2d} (from {parent.get(t, -1) + 1:2d}) {d[i]:6.2f}% "
              f"{point_kind(result, i):28} bone end {e[b]:6.2f}% {end}")


def joint_errors(result, true_joints, diagonal):
    points = skeleton_points(result)
    d = np.linalg.norm(true_joints[:, None] - points[None], axis=2)
    nearest = d.min(axis=1) / diagonal * 100
    # Extra joints: extracted joints (kinematic_skeleton's) that are no true joint's nearest joint.
    J = result.num_joints
    extra = 0
    if J:
        dj = np.linalg.norm(true_joints[:, None] - result.joints[None], axis=2)
        claimed = set(np.argmin(dj, axis=1).tolist())
        extra = J - len(claimed)
    return nearest, extra


def winding_numbers(V, F, points):
    """Generalised winding number of the triangle mesh (V, F) at each point (numpy)."""
    out = np.empty(len(points))
    for i, p in enumerate(points):
        a, b, c = (V[F[:, j]] - p for j in range(3))
        la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
        det = np.einsum("ij,ij->i", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("ij,ij->i", a, b) * lc + np.einsum("ij,ij->i", b, c) * la
               + np.einsum("ij,ij->i", c, a) * lb)
        out[i] = np.sum(2 * np.arctan2(det, den)) / (4 * np.pi)
    return out


def bone_samples_outside(V, F, result, per_bone=9):
    """Samples outside the rest mesh, of per_bone along every bone (the root bones too)."""
    t = np.linspace(0, 1, per_bone)[None, :, None]
    heads = np.concatenate([result.bone_heads, result.root_bone_heads])
    tails = np.concatenate([result.bone_tails, result.root_bone_tails])
    points = (heads[:, None] * (1 - t) + tails[:, None] * t).reshape(-1, 3)
    return int(np.sum(np.abs(winding_numbers(V, F, points)) < 0.5)), len(points)


def volume_centre(V, F):
    """Centroid of the solid the rest mesh encloses: signed tetrahedra from the vertices' mean
    over the faces and over a fan capping each hole (its border edges reversed, to the border's
    centroid), so an open tube's ends count as closed."""
    o = V.mean(axis=0)
    tris = [V[F] - o]
    edges = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    key = np.sort(edges, axis=1)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    border = edges[counts[inverse.ravel()] == 1]
    if len(border):
        # Hole loops: connected components of the border edges' vertices.
        component = connected_components(border.ravel(), border)
        loop = np.array([component[int(a)] for a in border[:, 0]])
        for r in np.unique(loop):
            e = border[loop == r]
            c = V[np.unique(e)].mean(axis=0)
            cap = np.stack([V[e[:, 1]], V[e[:, 0]], np.broadcast_to(c, (len(e), 3))], axis=1)
            tris.append(cap - o)
    t = np.concatenate(tris)
    vol = np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])) / 6.0
    return o + (vol[:, None] * t.sum(axis=1) / 4.0).sum(axis=0) / vol.sum()


def nearest_surface_point(V, F, p):
    """The point of the triangle mesh (V, F) nearest p: per face, the plane's foot when it lies
    in the triangle, else the nearest point of its three edges."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    n = np.cross(b - a, c - a)
    nn = np.einsum("ij,ij->i", n, n)
    ok = nn > 0
    foot = p - (np.einsum("ij,ij->i", p - a, n) / np.where(ok, nn, 1))[:, None] * n
    inside = ok.copy()
    for u, v in ((a, b), (b, c), (c, a)):  # the foot on the inner side of every edge
        inside &= np.einsum("ij,ij->i", np.cross(v - u, foot - u), n) >= 0
    best = np.where(inside[:, None], foot, np.inf)
    for u, v in ((a, b), (b, c), (c, a)):
        d = v - u
        t = np.clip(np.einsum("ij,ij->i", p - u, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0, 1)
        q = u + t[:, None] * d
        closer = np.linalg.norm(q - p, axis=1) < np.linalg.norm(best - p, axis=1)
        best[closer] = q[closer]
    return best[np.argmin(np.linalg.norm(best - p, axis=1))]


def segment_distance(p, head, tail):
    d = tail - head
    t = np.clip(np.dot(p - head, d) / max(np.dot(d, d), 1e-300), 0, 1)
    return float(np.linalg.norm(head + t * d - p))


def root_distance(V, F, result):
    """Distance (% of the diagonal) from the nearest root bone to the volume centre, or to the
    surface point nearest it when the centre is outside the mesh (then also returns False)."""
    centre = volume_centre(V, F)
    inside = abs(winding_numbers(V, F, centre[None])[0]) >= 0.5
    target = centre if inside else nearest_surface_point(V, F, centre)
    if result.num_root_bones:  # the non-deforming root bones (option root_bone)
        heads, tails = result.root_bone_heads, result.root_bone_tails
    else:
        roots = np.flatnonzero(np.asarray(result.bone_parents) < 0)
        heads, tails = result.bone_heads[roots], result.bone_tails[roots]
    d = min(segment_distance(target, h, t) for h, t in zip(heads, tails))
    return d / result.bbox_diagonal * 100, inside


BEND_CORE_WEIGHT = 0.8  # a bone's core: the vertices it moves with at least this weight
BEND_DEGREES = 20.0  # issue 17 item 1: a part bending this much needs a joint


def core_bend(frames, members, axis):
    """The largest bend (degrees, any frame) inside the vertex set members along axis (unit):
    the set cut across the axis at 1/3, 1/2 and 2/3 of its vertices, each side's rotation from
    the rest pose fitted (Kabsch) per frame, the bend the angle by which one relative to the
    other swings the axis (a twist about the axis is no bend)."""
    rest = frames[0]
    order = np.argsort(rest[members] @ axis)
    worst = 0.0
    for cut in (1 / 3, 1 / 2, 2 / 3):
        k = int(cut * len(order))
        rotations = []
        for side in (members[order[:k]], members[order[k:]]):
            A = rest[side] - rest[side].mean(axis=0)
            B = frames[:, side] - frames[:, side].mean(axis=1, keepdims=True)
            U, _, Vt = np.linalg.svd(np.einsum("ni,knj->kij", A, B))
            D = np.ones((len(frames), 3))
            D[:, 2] = np.sign(np.linalg.det(U @ Vt))
            rotations.append(np.einsum("kji,kj,klj->kil", Vt, D, U))  # B ~ R A
        relative = np.einsum("kji,kjl->kil", rotations[0], rotations[1])
        cosine = np.einsum("i,kij,j->k", axis, relative, axis)
        worst = max(worst, float(np.degrees(np.arccos(np.clip(cosine, -1, 1))).max()))
    return worst


def inner_bends(frames, result, min_vertices=30):
    """Per bone whose core (BEND_CORE_WEIGHT) has at least min_vertices vertices, (bend of the
    core, bend of the core's vertices of the bone's own segment or None when fewer than
    min_vertices), each core_bend along the bone's axis. Where the rig's weights follow a joint,
    the core stops at it; a core that bends moves with one bone where the body bends: a missing
    joint when its own segment bends too, else weights that spread the bone past its joint onto
    another segment (a segment boundary the weights do not follow)."""
    weights = np.asarray(result.weights)
    labels = np.asarray(result.vertex_labels)
    out = {}
    for s in range(result.num_segments):
        members = np.flatnonzero(weights[:, s] >= BEND_CORE_WEIGHT)
        axis = result.bone_tails[s] - result.bone_heads[s]
        if len(members) < min_vertices or not np.linalg.norm(axis) > 0:
            continue
        axis = axis / np.linalg.norm(axis)
        own = members[labels[members] == s]
        out[s] = (core_bend(frames, members, axis),
                  core_bend(frames, own, axis) if len(own) >= min_vertices else None)
    return out


def render(path, name, F, frames, result, true_joints=None):
    import skeleton_render as R

    images = []
    for k in sorted({0, len(frames) // 2, len(frames) - 1}):
        heads, tails = result.bone_positions(k)
        S = len(heads)
        points = np.concatenate([heads, tails])
        colours = [(200, 0, 0)] * S + [(0, 0, 200)] * S
        images.append(R.render(frames[k], F, result.face_labels, points=points,
                               edges=[(s, S + s) for s in range(S)], point_colors=colours,
                               view=VIEWS.get(name, "front"), size=320,
                               extra_points=true_joints if k == 0 else None))
    R.write_png(path, R.montage(images, len(images)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--render", help="directory for PNG pictures")
    parser.add_argument("--only", nargs="*", help="names to run (default: all)")
    parser.add_argument("--option", action="append", help="extract_skeleton option name=value")
    parser.add_argument("--names", action="store_true", help="print the bone names")
    parser.add_argument("--bends", action="store_true",
                        help="print the bones whose core bends 20 degrees or more inside, and how much its "
                             "own segment's part of it bends (/-: under 30 vertices)")
    parser.add_argument("--joints", action="store_true",
                        help="print every true joint's distance and nearest point (gt-rig models)")
    args = parser.parse_args(argv)
    if not os.path.isdir(DATA):
        print(f"no shared data at {DATA}")
        return 0
    options = option_values(args.option)
    options.setdefault("up_axis", 1)  # the shared OBJ files are y-up (bone names: legs, neck)
    if args.render:
        os.makedirs(args.render, exist_ok=True)
    names = args.only or GT_MODELS + SEQUENCES
    print(f"{'sequence':16} {'V':>6} {'K':>4} {'seg':>4} {'jnt':>4} {'err%':>6} {'core%':>6} {'art':>5} "
          f"{'cuts':>4} {'vol':>5} {'gtJ':>4} {'mean%':>6} {'max%':>6} {'extra':>5} {'bmean%':>6} "
          f"{'bmax%':>6} {'+rmean':>6} {'+rmax':>6} {'time s':>7} "
          f"{'out b/a':>9} {'LR':>3} {'root%':>6}")
    for name in names:
        true_joints = None
        if name in GT_MODELS:
            F, frames, true_joints, true_bones = gt_sequence(name)
        else:
            F, frames = named_sequence(name)
        start = time.perf_counter()
        result = extract_skeleton(F, frames, **options)
        elapsed = time.perf_counter() - start
        row = (f"{name:16} {frames.shape[1]:6d} {frames.shape[0]:4d} {result.num_segments:4d} "
               f"{result.num_joints:4d} {result.error_percent:6.2f} {result.core_error_percent:6.2f} "
               f"{'yes' if result.articulated else 'NO':>5} {result.num_motion_cuts:4d} "
               f"{result.min_volume_ratio:5.2f} ")
        if true_joints is not None:
            nearest, extra = joint_errors(result, true_joints, result.bbox_diagonal)
            ends = bone_end_errors(result, true_joints, result.bbox_diagonal)
            with_root = bone_end_errors(result, true_joints, result.bbox_diagonal, True)
            row += (f"{len(true_joints):4d} {nearest.mean():6.2f} {nearest.max():6.2f} {extra:5d} "
                    f"{ends.mean():6.2f} {ends.max():6.2f} {with_root.mean():6.2f} "
                    f"{with_root.max():6.2f} ")
        else:
            row += f"{'':4} {'':6} {'':6} {'':5} {'':6} {'':6} {'':6} {'':6} "
        outside, samples = bone_samples_outside(frames[0], F, result)
        paired = sum(name.endswith((".L", ".R")) for name in result.bone_names)
        root, centre_inside = root_distance(frames[0], F, result)
        print(row + f"{elapsed:7.2f} {result.bone_samples_outside_before:4d}/{outside:<4d} {paired:3d} "
              f"{root:6.2f}{'' if centre_inside else '*'}", flush=True)
        if args.names:
            print("    " + " ".join(f"{s}:{n}<{p}" for s, (n, p) in
                                    enumerate(zip(result.bone_names, result.bone_parents)))
                  + "".join(f" {n}>{c}" for n, c in zip(result.root_bone_names,
                                                         result.root_bone_children)))
        if args.bends:
            bends = inner_bends(frames, result)
            bent = sorted(s for s, (a, _) in bends.items() if a >= BEND_DEGREES)
            inside = [s for s in bent if bends[s][1] is not None and bends[s][1] >= BEND_DEGREES]
            print(f"    cores bending {BEND_DEGREES:.0f} degrees or more: {len(bent)} of {len(bends)}"
                  f", {len(inside)} inside their own segment (core/own):"
                  + "".join(f" {result.bone_names[s]}({s}):{bends[s][0]:.0f}/"
                            + ("-" if bends[s][1] is None else f"{bends[s][1]:.0f}") for s in bent))
        if args.joints and true_joints is not None:
            print_joint_rows(result, true_joints, true_bones, result.bbox_diagonal)
        if args.render:
            render(os.path.join(args.render, f"{name}.png"), name, F, frames, result, true_joints)
    return 0


if __name__ == "__main__":
    sys.exit(main())
