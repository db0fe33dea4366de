"""Retargeting: a clip of one skeleton baked into a clip of another, through a bone map
(playback/bone_map.BoneMap: ``pairs`` target joint -> source joint, ``slot``, and the two
skeletons' humanoid facts ``source`` / ``target`` with ``joints``, ``forward``, ``leg_length``).

In a common world frame, per mapped joint (sj -> tj), with F the yaw turning the source's
facing onto the target's:
  R_t(f) = F R_s(f) R_s0^T F^T  A  R_t0
the source joint's rotation away from its rest (in world, so rolls and parents do not matter)
applied to the target joint's rest, after A, the swing that points the target's rest bone
(towards its mapped child) along the source's rest bone: a T-pose source drives an A-pose target
from a T-pose, and limb directions agree. The root (hips) moves by the source's displacement
from its rest (at the thighs' roots), turned by F and scaled by the ratio of leg lengths; heights
map above the floor, from the source's rest and the target turned into it, both stood on the
floor (so a BVH's rest, hanging about the origin, lifts nothing). Unmapped joints (fingers the
source lacks, twist bones, extras) keep their rest local transform; mapped joints keep the
target's own bone lengths. All frames at once: one vectorised step per depth level.
"""

from __future__ import annotations

import numpy as np

from . import quat
from .clip import Channel, Clip, build_clip
from .hierarchy import local_matrices, local_to_world
from .sampling import LocalPose, sample
from .skeleton import Skeleton

MAX_FPS = 60.0


def rotations(world: np.ndarray) -> np.ndarray:
    """The rotation part (..., 3, 3) of affine matrices, scale divided out."""
    r = world[..., :3, :3]
    return r / np.linalg.norm(r, axis=-2, keepdims=True)


def bake_times(clip: Clip, fps: float | None = None) -> np.ndarray:
    """Uniform times over the clip at its own key rate (at most MAX_FPS) or ``fps``."""
    keys = clip.key_times
    length = clip.duration - clip.start
    if fps is None:
        step = float(np.median(np.diff(keys))) if len(keys) > 1 else 1.0 / 30.0
        fps = min(MAX_FPS, 1.0 / max(step, 1e-6))
    n = max(2, int(round(length * fps)) + 1)
    return np.linspace(clip.start, clip.duration, n)


def _yaw(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rotation about +Y turning horizontal direction a onto b."""
    angle = np.arctan2(b[0], b[2]) - np.arctan2(a[0], a[2])
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def swing(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation (3, 3) turning direction a onto direction b."""
    a = a / (np.linalg.norm(a) or 1.0)
    b = b / (np.linalg.norm(b) or 1.0)
    v, c = np.cross(a, b), float(np.dot(a, b))
    if c < -1.0 + 1e-9:  # opposite: half a turn about any perpendicular axis
        axis = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        axis /= np.linalg.norm(axis)
        return 2.0 * np.outer(axis, axis) - np.eye(3)
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k / (1.0 + c)


def rest_world(skeleton: Skeleton) -> np.ndarray:
    """(J, 4, 4) world matrices of the rest pose."""
    local = local_matrices(skeleton, skeleton.rest_translation[None], skeleton.rest_rotation[None],
                           skeleton.rest_scale[None])
    return local_to_world(skeleton, local)[0]



def direction_child(bone_map, target: Skeleton, tj: int) -> int | None:
    """The mapped target joint that gives tj its bone direction: the nearest mapped descendant,
    preferring the spine / neck for the trunk and the middle finger for a hand."""
    kids = [k for k in bone_map.pairs if k != tj and _nearest_mapped_ancestor(target, k, bone_map) == tj]
    if not kids:
        return None
    centre = [k for k in kids if bone_map.slot[k] in ("spine", "chest", "neck", "head")]
    middle = [k for k in kids if "middle" in target.names[k].lower()]
    return (centre or middle or sorted(kids))[0]


def _nearest_mapped_ancestor(skeleton: Skeleton, j: int, bone_map) -> int:
    p = int(skeleton.parents[j])
    while p >= 0 and p not in bone_map.pairs:
        p = int(skeleton.parents[p])
    return p


def alignments(bone_map, source: Skeleton, target: Skeleton, facing: np.ndarray) -> dict[int, np.ndarray]:
    """A per mapped target joint: the swing of its rest bone onto the source's (turned by ``facing``);
    a joint without a mapped child inherits its nearest mapped ancestor's."""
    ps, pt = rest_world(source)[:, :3, 3], rest_world(target)[:, :3, 3]
    out: dict[int, np.ndarray] = {}
    for tj in sorted(bone_map.pairs):  # parents first
        tk = direction_child(bone_map, target, tj)
        if tk is not None:
            ds = facing @ (ps[bone_map.pairs[tk]] - ps[bone_map.pairs[tj]])
            dt = pt[tk] - pt[tj]
            if np.linalg.norm(ds) > 1e-9 and np.linalg.norm(dt) > 1e-9:
                out[tj] = swing(dt, ds)
                continue
        anc = _nearest_mapped_ancestor(target, tj, bone_map)
        out[tj] = out.get(anc, np.eye(3))
    return out


def retarget(source: Skeleton, clip: Clip, target: Skeleton, bone_map, name: str | None = None,
             fps: float | None = None, interp: str = "auto") -> Clip:
    """``clip`` (on ``source``) as a clip on ``target``: rotations of every mapped joint, the hips'
    translation, keyed at ``bake_times``."""
    times = bake_times(clip, fps)
    src_world = local_to_world(source, _local(source, sample(clip, source, times, interp)))
    local = retarget_frames(source, src_world, target, bone_map)
    hips_t = bone_map.target.joints.get("hips")
    channels = []
    for tj in sorted(bone_map.pairs):
        channels.append(Channel(tj, "rotation", "LINEAR", times - clip.start, _continuous(local.rotation[:, tj])))
    if hips_t is not None and hips_t in bone_map.pairs:
        channels.append(Channel(hips_t, "translation", "LINEAR", times - clip.start, local.translation[:, hips_t]))
    return build_clip(name or clip.name, channels)


def _local(skeleton: Skeleton, pose: LocalPose) -> np.ndarray:
    return local_matrices(skeleton, pose.translation, pose.rotation, pose.scale)


def retarget_frames(source: Skeleton, src_world: np.ndarray, target: Skeleton, bone_map) -> LocalPose:
    """Target local poses (F, Jt, .) for source world matrices (F, Js, 4, 4)."""
    facing = _yaw(bone_map.source.forward, bone_map.target.forward)
    frames = np.concatenate([src_world, rest_world(source)[None]])  # + the source's rest, for the hips
    out = _rotations(source, frames, target, bone_map, facing)
    _place_hips(frames, target, bone_map, facing, out)
    return LocalPose(out.translation[:-1], out.rotation[:-1], out.scale[:-1])


def _rotations(source: Skeleton, src_world: np.ndarray, target: Skeleton, bone_map, facing) -> LocalPose:
    """The target's rest with every mapped joint turned to R_t(f), frame by frame."""
    align = alignments(bone_map, source, target, facing)
    rs0, rt0 = rotations(rest_world(source)), rotations(rest_world(target))
    rs = rotations(src_world)
    f = len(src_world)
    desired = {tj: facing @ rs[:, sj] @ rs0[sj].T @ facing.T @ align[tj] @ rt0[tj]
               for tj, sj in bone_map.pairs.items()}
    rest = LocalPose.rest(target, f)
    local_r = quat.to_matrix(rest.rotation)  # (F, J, 3, 3)
    world_r = np.empty_like(local_r)
    roots = np.flatnonzero(target.parents < 0)
    world_r[:, roots] = rt0[roots]
    _root_desired(roots, desired, local_r, world_r)
    for idx, par in target.levels:
        world_r[:, idx] = world_r[:, par] @ local_r[:, idx]
        for k, j in enumerate(idx):  # only the mapped joints of this level: few per level
            if j in desired:
                local_r[:, j] = np.swapaxes(world_r[:, par[k]], -1, -2) @ desired[j]
                world_r[:, j] = desired[j]
    return LocalPose(rest.translation.copy(), quat.from_matrix(local_r), rest.scale.copy())


def _root_desired(roots, desired, local_r, world_r) -> None:
    for j in roots:
        if j in desired:
            local_r[:, j] = desired[j]
            world_r[:, j] = desired[j]


def _place_hips(src_world, target, bone_map, facing, out: LocalPose) -> None:
    """The target's hips moved so its pelvis (``_pelvis``) follows the source's, turned by the facing
    and scaled by leg lengths. Heights map above the floor from a pose both stand in alike: the
    source's rest (the last frame) and the target turned into it, each stood on the floor
    (``_lift``). The target's own rest would do only where the two rests agree: a BVH's hangs about
    the origin (its standing height came in as a displacement), legs splayed and feet flat."""
    hs, ht = bone_map.source.joints.get("hips"), bone_map.target.joints.get("hips")
    if hs is None or ht is None:
        return
    scale = bone_map.target.leg_length / max(bone_map.source.leg_length, 1e-9)
    world = local_to_world(target, _local(target, out))  # the hips still at their rest translation
    ps, pt = _pelvis(bone_map.source, src_world), _pelvis(bone_map.target, world)  # (F + 1, 3)
    want = pt[-1] + scale * (ps - ps[-1]) @ facing.T
    want[:, 1] += _lift(bone_map.target, world[-1]) - scale * _lift(bone_map.source, src_world[-1])
    hips = world[:, ht, :3, 3] + want - pt  # (F + 1, 3) world
    parent = int(target.parents[ht])
    if parent < 0:
        out.translation[:, ht] = hips
        return
    inv = np.linalg.inv(world[:, parent])
    out.translation[:, ht] = np.einsum("fij,fj->fi", inv[:, :3, :3], hips) + inv[:, :3, 3]


def _pelvis(humanoid, world: np.ndarray) -> np.ndarray:
    """(F, 3) where the legs hang from: the middle of the thighs' roots (else the hips joint). The
    leg-length scale holds from there down; from the hips joint, a pelvis tilt would move the
    thighs by each rig's own hips-to-thigh offset, lifting or sinking the feet."""
    legs = [humanoid.joints[k] for k in ("left_upperleg", "right_upperleg") if k in humanoid.joints]
    return world[:, legs if len(legs) == 2 else [humanoid.joints["hips"]]][..., :3, 3].mean(axis=1)


def _lift(humanoid, world: np.ndarray) -> float:
    """How far the pose ``world`` (J, 4, 4) rises to stand on the floor as the rest stands: its soles
    ``clearance`` above y = 0 (0: the pose as it is, without soles)."""
    if not humanoid.soles:
        return 0.0
    return humanoid.clearance - float(world[list(humanoid.soles), 1, 3].min())


def _continuous(q: np.ndarray) -> np.ndarray:
    """Quaternion keys with no sign flips between neighbours (so LINEAR keys slerp the short way)."""
    q = quat.normalize(q)
    flips = np.sum(q[1:] * q[:-1], axis=-1) < 0
    sign = np.concatenate([[1.0], np.where(np.cumsum(flips) % 2 == 1, -1.0, 1.0)])
    return q * sign[:, None]
