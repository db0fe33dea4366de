"""Inverse kinematics over a leading batch axis N: analytic two-bone IK with a pole vector and a
soft reach limit, foot contacts detected in a clip, and a look-at (aim) constraint.

Everything works on world matrices (N, J, 4, 4) and hands back new local rotations, so the
engine applies IK as a layer on the blended local pose, before the procedural shake.

Foot contacts (``foot_contacts``): a foot is in contact on a frame when its ankle is at most
CONTACT_HEIGHT x leg length above the lowest height that ankle reaches in the clip AND its
horizontal speed is at most CONTACT_SPEED x leg length per second (for a 0.85 m leg: 5 cm
and 25 cm/s). A contact run locks the ankle at its mean position over the run; the lock fades in and out over
LOCK_FADE seconds around the run so a released foot does not pop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import quat

CONTACT_HEIGHT = 0.06
CONTACT_SPEED = 0.30
LOCK_FADE = 0.12
SOFT = 0.03  # the last 3% of a chain's reach is approached smoothly (no knee snap at full extension)


def between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Quaternions (..., 4) of the smallest rotation turning directions u onto v (..., 3)."""
    u = u / np.maximum(np.linalg.norm(u, axis=-1, keepdims=True), 1e-12)
    v = v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)
    w = 1.0 + np.sum(u * v, axis=-1, keepdims=True)
    axis = np.cross(u, v)
    opposite = w[..., 0] < 1e-9
    if np.any(opposite):  # half a turn about any axis perpendicular to u
        perp = np.cross(u, np.where(np.abs(u[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]))
        axis = np.where(opposite[..., None], perp, axis)
        w = np.where(opposite[..., None], 0.0, w)
    return quat.normalize(np.concatenate([axis, w], axis=-1))


def soft_reach(d: np.ndarray, reach: np.ndarray, soft: float = SOFT) -> np.ndarray:
    """The distance actually reached: d up to (1 - soft) of the reach, then an exponential approach
    that never quite straightens the chain."""
    band = np.maximum(soft * reach, 1e-9)
    hard = reach - band
    return np.where(d <= hard, d, hard + band * (1.0 - np.exp(-np.maximum(d - hard, 0.0) / band)))


def two_bone(a, b, c, target, pole, soft: float = SOFT):
    """New knee / ankle positions and the world rotations (..., 4) to apply at a and at b.

    a, b, c: (..., 3) root, mid and end joints; target: where c should go; pole: a point the
    mid joint bends towards. Lengths are kept; the bend lies in the plane of a, target and pole.
    """
    l1 = np.linalg.norm(b - a, axis=-1)
    l2 = np.linalg.norm(c - b, axis=-1)
    to_t = target - a
    d_raw = np.maximum(np.linalg.norm(to_t, axis=-1), 1e-9)
    d = np.clip(soft_reach(d_raw, l1 + l2, soft), np.abs(l1 - l2) + 1e-9, None)
    axis = to_t / d_raw[..., None]
    bend = _perpendicular(pole - a, axis)
    bend = np.where(np.linalg.norm(bend, axis=-1, keepdims=True) > 1e-9, bend, _perpendicular(b - a, axis))
    bend /= np.maximum(np.linalg.norm(bend, axis=-1, keepdims=True), 1e-12)
    cos_a = np.clip((l1 * l1 + d * d - l2 * l2) / (2 * l1 * d), -1.0, 1.0)
    knee = a + l1[..., None] * (cos_a[..., None] * axis + np.sqrt(1 - cos_a * cos_a)[..., None] * bend)
    end = a + d[..., None] * axis
    r_a = between(b - a, knee - a)
    c_after = knee + quat.rotate(r_a, c - b)
    r_b = between(c_after - knee, end - knee)
    return knee, end, r_a, r_b


def _perpendicular(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    return v - np.sum(v * axis, -1, keepdims=True) * axis


@dataclass(frozen=True)
class Limbs:
    """Joint indices (L,) of L two-bone chains: upper (hip / shoulder), mid (knee / elbow), end."""

    upper: np.ndarray
    mid: np.ndarray
    end: np.ndarray


def world_rotation(world: np.ndarray) -> np.ndarray:
    r = world[..., :3, :3]
    return quat.from_matrix(r / np.linalg.norm(r, axis=-2, keepdims=True))


def solve_limbs(world: np.ndarray, parents: np.ndarray, limbs: Limbs, target: np.ndarray, pole: np.ndarray,
                weight: np.ndarray, local_rotation: np.ndarray, soft: float = SOFT) -> None:
    """Bend every limb so its end reaches ``target`` (N, L, 3) at ``weight`` (N, L), keeping the end's
    world orientation; writes the limbs' local rotations (N, J, 4) in place. One pass for all limbs."""
    a, b, c = (world[:, j][..., :3, 3] for j in (limbs.upper, limbs.mid, limbs.end))
    goal = c + weight[..., None] * (target - c)
    _, _, r_a, r_b = two_bone(a, b, c, goal, pole, soft)
    joints = np.concatenate([limbs.upper, limbs.mid, limbs.end, parents[limbs.upper], parents[limbs.mid],
                             parents[limbs.end]])
    qa, qb, qc, pa, pb, pc = np.split(world_rotation(world[:, joints]), 6, axis=1)  # one conversion
    r_ba = quat.multiply(r_b, r_a)
    new_a, new_b = quat.multiply(r_a, qa), quat.multiply(r_ba, qb)
    # Joints between (twist bones) keep their local rotations: everything below a turns by r_a,
    # everything below b by r_b r_a.
    parent_b, parent_c = quat.multiply(r_a, pb), quat.multiply(r_ba, pc)
    local_rotation[:, limbs.upper] = quat.multiply(quat.conjugate(pa), new_a)
    local_rotation[:, limbs.mid] = quat.multiply(quat.conjugate(parent_b), new_b)
    local_rotation[:, limbs.end] = quat.multiply(quat.conjugate(parent_c), qc)  # the end keeps its orientation


def pole_points(world: np.ndarray, limbs: Limbs, forward: np.ndarray) -> np.ndarray:
    """(N, L, 3) poles in front of each mid joint along its current bend (``forward`` for a straight chain)."""
    a, b, c = (world[:, j][..., :3, 3] for j in (limbs.upper, limbs.mid, limbs.end))
    out = b - 0.5 * (a + c)
    length = np.linalg.norm(b - a, axis=-1, keepdims=True)
    straight = np.linalg.norm(out, axis=-1, keepdims=True) < 1e-3 * length
    out = np.where(straight, forward, out / np.maximum(np.linalg.norm(out, axis=-1, keepdims=True), 1e-12))
    return b + out * length


def foot_contacts(ankle: np.ndarray, times: np.ndarray, leg_length: float,
                  height: float = CONTACT_HEIGHT, speed: float = CONTACT_SPEED) -> np.ndarray:
    """(F,) bool: frames where an ankle (F, 3) is low and slow (see the module's thresholds)."""
    dt = np.gradient(times)
    vel = np.gradient(ankle[:, [0, 2]], axis=0) / np.maximum(dt, 1e-9)[:, None]
    low = ankle[:, 1] <= ankle[:, 1].min() + height * leg_length
    slow = np.linalg.norm(vel, axis=-1) <= speed * leg_length
    return low & slow


def lock_track(ankle: np.ndarray, times: np.ndarray, contact: np.ndarray,
               fade: float = LOCK_FADE) -> tuple[np.ndarray, np.ndarray]:
    """Per frame the lock target (F, 3) and weight (F,): each contact run pinned at its mean position,
    the weight 1 inside it, fading linearly to 0 over ``fade`` seconds on both sides."""
    f = len(times)
    starts = np.flatnonzero(contact & ~np.concatenate([[False], contact[:-1]]))
    ends = np.flatnonzero(contact & ~np.concatenate([contact[1:], [False]]))
    target = ankle.copy()
    weight = np.zeros(f)
    if not len(starts):
        return target, weight
    # For every frame: the run nearest in time (inside, or the one whose fade reaches it).
    t_start, t_end = times[starts], times[ends]
    gap = np.maximum(t_start[None, :] - times[:, None], 0.0) + np.maximum(times[:, None] - t_end[None, :], 0.0)
    run = np.argmin(gap, axis=1)
    g = gap[np.arange(f), run]
    hold = 2.0 * float(np.median(np.diff(times))) if f > 1 else 0.0  # fully locked a frame or two beyond
    weight = np.clip(1.0 - (g - hold) / max(fade, 1e-9), 0.0, 1.0)
    # Each run pinned at the mean of its ankle positions: the least reach asked of the leg.
    run_of_frame = np.cumsum(np.isin(np.arange(f), starts)) - 1
    inside = contact & (run_of_frame >= 0)
    sums = np.zeros((len(starts), 3))
    np.add.at(sums, run_of_frame[inside], ankle[inside])
    means = sums / np.maximum(np.bincount(run_of_frame[inside], minlength=len(starts)), 1)[:, None]
    target = means[run]
    return target, weight


def look_at(world: np.ndarray, parents: np.ndarray, joint: int, forward_local: np.ndarray, target: np.ndarray,
            weight: float, max_angle: float, local_rotation: np.ndarray) -> None:
    """Turn ``joint`` so its local ``forward_local`` axis points at ``target`` (N, 3), by at most
    ``max_angle`` radians, at ``weight``; writes its local rotation (N, J, 4) in place."""
    q = world_rotation(world[:, joint])
    fwd = quat.rotate(q, np.broadcast_to(forward_local, q.shape[:-1] + (3,)))
    want = target - world[:, joint, :3, 3]
    delta = between(fwd, want)
    angle = 2.0 * np.arccos(np.clip(np.abs(delta[:, 3]), 0.0, 1.0))
    limit = np.minimum(angle, max_angle) * weight
    u = np.where(angle > 1e-9, limit / np.maximum(angle, 1e-9), 0.0)
    delta = quat.slerp(np.broadcast_to(quat.IDENTITY, delta.shape), delta, u)
    parent = world_rotation(world[:, parents[joint]]) if parents[joint] >= 0 else np.broadcast_to(
        quat.IDENTITY, delta.shape)
    local_rotation[:, joint] = quat.multiply(quat.conjugate(parent), quat.multiply(delta, q))
