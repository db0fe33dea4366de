"""The contract between the readers and the runtime, checked once for every format.

Whatever a reader built (glTF, .x, or any later format), the runtime may then trust it: every array
finite, every index in range, the hierarchy small and shallow enough to evaluate per frame, every
inverse bind matrix invertible, and no pose the clips can reach overflowing float32 (the palette's
type). A model that breaks the contract is refused with one line naming the part; a singular
inverse bind matrix is the one repair (the joint's rest pose is used instead, with a warning), since
users would rather see the model.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..anim.hierarchy import local_matrices, local_to_world
from ..errors import ModelError

MAX_NODES = 1 << 17  # every node is evaluated every frame
MAX_DEPTH = 4096  # local-to-world takes one batched step per depth level
MAX_EXTENT = 1e10  # model units: any pose, vertex or matrix entry beyond this cannot be drawn in float32
# Where the worst-case bound below is looser than MAX_EXTENT but within this, float32 (3.4e38) cannot
# overflow in any pose, and the model's actual extents at its keys decide (``_sampled_reach``).
MAX_PROVEN = 1e30
SAMPLED_JOINT_POSES = 1 << 21  # what the sampled extents may evaluate in all (about a second)
CUBIC_TERM = 4 / 27  # the largest weight of a tangent in the cubic Hermite basis on [0, 1]
MAX_TIME = 1e7  # seconds (115 days): key times beyond this are garbage, not animation
# Each mesh a node draws is uploaded and skinned on its own, even when nodes share its data.
MAX_DRAWN_VERTICES = 1 << 23


def check_model(model) -> None:
    """Raise ModelError if ``model`` breaks the runtime's contract; repair singular bind matrices."""
    fail = _failer(model)
    _check_skeleton(model.skeleton, fail)
    _check_clips(model, fail)
    reach = _reach(model, max(_check_meshes(model, fail), 1.0))
    if not np.all(reach <= MAX_EXTENT):  # also catches NaN and inf
        worst = int(np.argmax(np.nan_to_num(reach, nan=np.inf)))
        fail(f"node {model.skeleton.names[worst]!r}: its transforms (rest pose or animation keys) can place "
             f"it beyond {MAX_EXTENT:g} units; the model cannot be drawn")
    _check_skins(model, fail)


def _failer(model):
    def fail(problem: str):
        raise ModelError(model.path, problem)

    return fail


def _finite(a, what: str, fail) -> None:
    a = np.asarray(a)
    if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
        fail(f"{what} contains NaN or infinite values")


def _check_skeleton(skel, fail) -> None:
    j = skel.joint_count  # none is valid (a glTF document may hold no scene): `info` describes it
    if j > MAX_NODES:
        fail(f"{j} nodes, more than the {MAX_NODES} this viewer evaluates per frame")
    if len(skel.levels) > MAX_DEPTH:
        fail(f"the node hierarchy is {len(skel.levels)} levels deep, more than {MAX_DEPTH}")
    bad = [n for n in skel.names if not isinstance(n, str)]
    if bad:
        fail(f"node name {bad[0]!r} is not a string")
    for name in ("rest_translation", "rest_rotation", "rest_scale"):
        bad = ~np.isfinite(getattr(skel, name)).all(axis=1)
        if bad.any():
            fail(f"node {skel.names[int(np.argmax(bad))]!r}: its rest transform is not finite (overflow or NaN)")
    _finite(skel.fixed_local_matrix, "the rest pose", fail)
    fixed = skel.fixed_local_matrix
    projective = ~np.all(np.abs(fixed[:, 3, :] - [0.0, 0.0, 0.0, 1.0]) <= 1e-6, axis=1)
    if projective.any():  # decomposition ignores the last row, the evaluation would not
        k = int(skel.fixed_local_index[np.argmax(projective)])
        fail(f"node {skel.names[k]!r}: its matrix is not affine (last row {fixed[np.argmax(projective), 3].tolist()})")


def _check_clips(model, fail) -> None:
    j = model.skeleton.joint_count
    for clip in model.clips:
        what = f"clip {clip.name!r}"
        if not isinstance(clip.name, str):
            fail(f"clip name {clip.name!r} is not a string")
        if not (np.isfinite(clip.start) and np.isfinite(clip.duration)) or \
                max(abs(clip.start), abs(clip.duration)) > MAX_TIME:
            fail(f"{what}: key times beyond {MAX_TIME:g} s")
        for track in clip.tracks:
            _finite(track.values, f"{what} {track.path} keys", fail)
            _finite(track.search, f"{what} {track.path} key times", fail)
            if len(track.targets) and (track.targets.min() < 0 or track.targets.max() >= j):
                fail(f"{what} animates node {int(track.targets.max())}, which does not exist")
        for morph in clip.morph_channels:
            _finite(morph.values, f"{what} morph weights", fail)
            if not 0 <= morph.target < j:
                fail(f"{what} animates the weights of node {morph.target}, which does not exist")


def _check_skins(model, fail) -> None:
    skel = model.skeleton
    rest_world = None
    for si, skin in enumerate(model.skins):
        what = f"skin {skin.name!r}"
        joints, ibm = np.asarray(skin.joints), np.asarray(skin.inverse_bind)
        if len(joints) == 0:
            fail(f"{what} has no joints")
        if joints.min() < 0 or joints.max() >= skel.joint_count:
            fail(f"{what} names joint {int(joints.max())}, which does not exist")
        if ibm.shape != (len(joints), 4, 4):
            fail(f"{what}: {ibm.shape} inverse bind matrices for {len(joints)} joints")
        finite = np.isfinite(ibm).all(axis=(1, 2))
        if not finite.all():
            k = int(np.argmin(finite))
            fail(f"{what}: the inverse bind matrix of joint {skel.names[joints[k]]!r} is not finite")
        if np.abs(ibm).max() > MAX_EXTENT:
            k = int(np.argmax(np.abs(ibm).max(axis=(1, 2))))
            fail(f"{what}: the inverse bind matrix of joint {skel.names[joints[k]]!r} has entries beyond "
                 f"{MAX_EXTENT:g}")
        singular = ~invertible(ibm)
        if singular.any():
            if rest_world is None:
                rest_world = local_to_world(skel, local_matrices(
                    skel, skel.rest_translation, skel.rest_rotation, skel.rest_scale))
            fixed = np.array(ibm)
            rest = rest_world[joints[singular]]
            ok = invertible(rest)
            fixed[np.flatnonzero(singular)[ok]] = np.linalg.inv(rest[ok])
            fixed[np.flatnonzero(singular)[~ok]] = np.eye(4)
            fixed.setflags(write=False)
            names = [skel.names[j] for j in joints[singular]]
            shown = ", ".join(repr(n) for n in names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")
            model.warnings.append(f"{what}: singular inverse bind matrix for joint {shown}; bound at the "
                                  "rest pose instead")
            model.skins[si] = dataclasses.replace(skin, inverse_bind=fixed)


def invertible(m: np.ndarray) -> np.ndarray:
    """(N,) whether each 4x4 affine matrix is safely invertible: its 3x3 part's determinant against the
    product of its row lengths (1 for a rotation, 0 for a collapsed axis) and a proper last row."""
    lin = m[:, :3, :3]
    norms = np.linalg.norm(lin, axis=2).prod(axis=1)
    with np.errstate(all="ignore"):
        det = np.abs(np.linalg.det(lin))
        ratio = np.where(norms > 0, det / np.where(norms > 0, norms, 1.0), 0.0)
    affine = np.allclose(m[:, 3, :3], 0.0, atol=1e-9) & np.isclose(m[:, 3, 3], 1.0)
    return (ratio > 1e-9) & affine if m.ndim == 3 and len(m) else np.zeros(len(m), bool)


def _check_meshes(model, fail) -> float:
    """Check every primitive; return the largest vertex coordinate magnitude."""
    j = model.skeleton.joint_count
    drawn = sum(m.vertex_count for m in model.meshes)
    if drawn > MAX_DRAWN_VERTICES:
        fail(f"its {len(model.meshes)} drawn meshes have {drawn} vertices in all, more than the "
             f"{MAX_DRAWN_VERTICES} this viewer draws")
    bound = 0.0
    weight_bound = _morph_weight_bound(model, fail)
    for mesh in model.meshes:
        what = f"mesh {mesh.name!r}"
        if not 0 <= mesh.node < j:
            fail(f"{what} is drawn by node {mesh.node}, which does not exist")
        if mesh.skin is not None and not 0 <= mesh.skin < len(model.skins):
            fail(f"{what} uses skin {mesh.skin}, which does not exist")
        skin_joints = len(model.skins[mesh.skin].joints) if mesh.skin is not None else 0
        for pi, prim in enumerate(mesh.primitives):
            pw = f"{what} primitive {pi}"
            bound = max(bound, _check_primitive(prim, pw, skin_joints, len(model.materials),
                                                mesh.skin is not None, fail)
                        + _check_targets(prim, pw, mesh.target_count, weight_bound, fail))
    return bound


def _morph_weight_bound(model, fail) -> float:
    """The largest morph weight magnitude the rest weights and any key can reach (cubic: twice)."""
    rest = model.skeleton.morph.rest
    _finite(rest, "the morph weights", fail)
    bound = float(np.abs(rest).max(initial=1.0))
    for clip in model.clips:
        for track in clip.morph_tracks:
            bound = max(bound, 2.0 * float(np.abs(track.values).max(initial=0.0)))
    return bound


def _check_targets(prim, what: str, count: int, weight_bound: float, fail) -> float:
    """Check a primitive's morph deltas; return how far they can move a vertex at the weights' bound."""
    targets = prim.targets
    if targets is None:
        if count:
            fail(f"{what} has no morph targets but its mesh has {count}")
        return 0.0
    reach = 0.0
    for name in ("positions", "normals", "tangents"):
        d = getattr(targets, name)
        if d is None:
            continue
        if d.shape != (count, prim.vertex_count, 3):
            fail(f"{what}: morph {name} have shape {d.shape}, expected ({count}, {prim.vertex_count}, 3)")
        _finite(d, f"{what} morph {name}", fail)
        if name == "positions":
            # summed in float64: the float32 deltas' largest values would overflow (a RuntimeWarning)
            reach = weight_bound * float(np.abs(d).max(axis=(1, 2), initial=0.0).sum(dtype=np.float64))
    return reach


def _check_primitive(prim, what: str, skin_joints: int, material_count: int, skinned: bool, fail) -> float:
    v = prim.vertex_count
    for name in ("positions", "normals", "texcoords", "colors", "weights", "tangents"):
        a = getattr(prim, name)
        if a is not None:
            if len(a) != v:
                fail(f"{what}: {len(a)} {name} for {v} vertices")
            _finite(a, f"{what} {name}", fail)
    if len(prim.indices) % 3:
        fail(f"{what} has {len(prim.indices)} indices, not a multiple of 3")
    if len(prim.indices) and int(prim.indices.max()) >= v:
        fail(f"{what} index {int(prim.indices.max())} is out of range ({v} vertices)")
    if prim.joints is not None and skinned and len(prim.joints) and int(prim.joints.max()) >= skin_joints:
        fail(f"{what} joint index {int(prim.joints.max())} >= the skin's joint count {skin_joints}")
    if prim.material is not None and not 0 <= prim.material < material_count:
        fail(f"{what} uses material {prim.material}, which does not exist")
    return float(np.abs(prim.positions).max(initial=0.0))


def _reach(model, vertex_bound: float) -> np.ndarray:
    """Per joint, how far from the origin a pose can place it or a vertex of ``vertex_bound`` it
    carries: the worst-case bound where that is within MAX_EXTENT; else, where the bound still
    proves float32 safe, the actual extents at the clips' keys (a deep chain multiplies every
    level's worst case into a bound far beyond where its poses really go)."""
    with np.errstate(all="ignore"):  # a length past float64 (offsets of 1e308) is inf, refused by the caller
        scale, translation = _world_bounds(model)
        bound = translation + scale * vertex_bound
    if np.all(bound <= MAX_EXTENT) or not np.all(bound <= MAX_PROVEN):
        return bound
    return _sampled_reach(model, vertex_bound)


def _world_bounds(model) -> tuple[np.ndarray, np.ndarray]:
    """Per joint, bounds on the world scale and the world translation's size over the rest pose and
    every clip in any interpolation mode: ``|t_world(j)| <= T(parent) + S(parent) |t(j)|``,
    ``S(j) = S(parent) s(j)`` (rotations keep lengths; a fixed matrix scales by its largest
    singular value; ``_channel_bound`` for what a cubic adds between keys)."""
    skel = model.skeleton
    t = np.linalg.norm(skel.rest_translation, axis=1)
    s = np.abs(skel.rest_scale).max(axis=1)
    if len(skel.fixed_local_index):
        fm = skel.fixed_local_matrix
        t[skel.fixed_local_index] = np.linalg.norm(fm[:, :3, 3], axis=1)
        s[skel.fixed_local_index] = np.linalg.norm(fm[:, :3, :3], ord=2, axis=(1, 2))
    for clip in model.clips:
        for track in clip.tracks:
            if track.path == "rotation" or not len(track.values) or not len(track.targets):
                continue
            target = t if track.path == "translation" else s
            np.maximum.at(target, track.targets, _channel_bound(track))
    with np.errstate(all="ignore"):
        world_t, world_s = t.copy(), s.copy()
        for idx, par in skel.levels:
            world_t[idx] = world_t[par] + world_s[par] * t[idx]
            world_s[idx] = world_s[par] * s[idx]
    return world_s, world_t


def _channel_bound(track) -> np.ndarray:
    """(C,) per channel of a translation or scale track, a bound on its value's size at any time:
    its largest key (linear and step stay between keys) plus what a cubic adds, each tangent term
    weighing at most 4/27: Catmull-Rom's tangents (forced cubic) are within the keys' spread,
    CUBICSPLINE's are the file's tangents times the key interval. Constant keys bound themselves,
    so a deep chain of animated unit scales stays at 1 instead of doubling per level."""
    starts = track.offsets[:-1]
    cubic = track.interpolation == "CUBICSPLINE"
    keys = track.values[:, 1] if cubic else track.values

    def size(v):  # a translation's length; a scale's largest factor
        return np.linalg.norm(v, axis=-1) if track.path == "translation" else np.abs(v).max(axis=-1)

    largest = np.maximum.reduceat(size(keys), starts)
    if cubic:
        gaps = np.append(np.diff(track.times), 0.0)
        gaps[track.offsets[1:] - 1] = 0.0  # no interval from a channel's last key to the next channel
        tangents = np.maximum.reduceat(size(track.values[:, [0, 2]]).max(axis=1), starts)
        extra = tangents * np.maximum.reduceat(gaps, starts)
    else:
        extra = size(np.maximum.reduceat(keys, starts) - np.minimum.reduceat(keys, starts))
    return largest + 2 * CUBIC_TERM * extra


def _sampled_reach(model, vertex_bound: float) -> np.ndarray:
    """Per joint, the farthest the rest pose and each clip at its keys and halfway between them
    place the joint and a vertex of ``vertex_bound`` it carries: the world matrices themselves
    (evenly thinned keys where a clip has more than its share of SAMPLED_JOINT_POSES)."""
    from ..anim.pose import evaluate

    skel = model.skeleton
    joints = max(skel.joint_count, 1)
    share = max(4, SAMPLED_JOINT_POSES // joints // max(len(model.clips), 1))
    reach = _pose_reach(evaluate(skel, [], None, [0.0]).world, vertex_bound)
    for clip in model.clips:
        keys = np.unique(np.concatenate([clip.start + np.zeros(1)] + [tr.times for tr in clip.tracks]))
        if len(keys) > share // 2:
            keys = keys[np.linspace(0, len(keys) - 1, share // 2).round().astype(np.int64)]
        times = np.concatenate([keys, (keys[:-1] + keys[1:]) / 2])
        step = max(1, (1 << 16) // joints)  # poses per batch: world matrices of ~2^16 joints at once
        for k in range(0, len(times), step):
            world = evaluate(skel, [], clip, times[k:k + step]).world
            reach = np.maximum(reach, _pose_reach(world, vertex_bound))
    return reach


def _pose_reach(world: np.ndarray, vertex_bound: float) -> np.ndarray:
    """(J,) over the batch of (N, J, 4, 4) world matrices: |translation| + |linear part| x vertex_bound
    (the Frobenius norm, at least the largest singular value)."""
    with np.errstate(all="ignore"):
        t = np.linalg.norm(world[..., :3, 3], axis=-1)
        s = np.linalg.norm(world[..., :3, :3], axis=(-2, -1))
        return np.nan_to_num(t + s * vertex_bound, nan=np.inf).max(axis=0)
