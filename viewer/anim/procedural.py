"""Procedural motion layered over the baked animation, batched over N.

The shake follows the paper this viewer is built on:
    factor   = cos(t * speed) * amplitude
    modifier = 1.0 at the subtree root; one level down, ``if modifier > 0.1:
               modifier += attenuation``, then clamped at 0; 0 outside the subtree
    f        = factor * modifier * (1 - fade)
    local   <- local @ T(trans * f * u) @ Rz(rot.z f) @ Ry(rot.y f) @ Rx(rot.x f)
with u = 1% of the skeleton's bind-pose height. A band-limited noise shake
and a damped-spring chain go beyond sine and cosine.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .skeleton import Skeleton


def shake_modifiers(skeleton: Skeleton, root: int | None, attenuation: float) -> np.ndarray:
    """(J,) per-bone modifiers of the shake rule, for the subtree at ``root`` (None: every root)."""
    parents = skeleton.parents
    mod = np.zeros(skeleton.joint_count)
    inside = np.zeros(skeleton.joint_count, bool)
    if root is None:
        starts = parents < 0
    else:
        starts = np.zeros(skeleton.joint_count, bool)
        starts[root] = True
    mod[starts] = 1.0
    inside[starts] = True
    for idx, par in skeleton.levels:  # one vectorised step per depth level
        grow = inside[par] & ~starts[idx]
        m = mod[par]
        m = np.where(m > 0.1, m + attenuation, m)
        mod[idx] = np.where(grow, np.maximum(m, 0.0), mod[idx])
        inside[idx] |= grow
    return mod


def shake_factor(t, speed: float, amplitude: float) -> np.ndarray:
    return np.cos(np.asarray(t, np.float64) * speed) * amplitude


def euler_zyx(ax, ay, az) -> np.ndarray:
    """Rz(az) @ Ry(ay) @ Rx(ax) as (..., 3, 3), written out."""
    cx, sx, cy, sy, cz, sz = np.cos(ax), np.sin(ax), np.cos(ay), np.sin(ay), np.cos(az), np.sin(az)
    m = np.empty(np.shape(ax) + (3, 3))
    m[..., 0, 0] = cz * cy
    m[..., 0, 1] = cz * sy * sx - sz * cx
    m[..., 0, 2] = cz * sy * cx + sz * sx
    m[..., 1, 0] = sz * cy
    m[..., 1, 1] = sz * sy * sx + cz * cx
    m[..., 1, 2] = sz * sy * cx - cz * sx
    m[..., 2, 0] = -sy
    m[..., 2, 1] = cy * sx
    m[..., 2, 2] = cy * cx
    return m


def offset_matrices(f: np.ndarray, trans, rot, unit: float) -> np.ndarray:
    """T(trans * f * u) @ Rz(rot.z f) @ Ry(rot.y f) @ Rx(rot.x f) for every f (..., J)."""
    f = np.asarray(f, np.float64)
    rot = np.asarray(rot, np.float64)
    m = np.zeros(f.shape + (4, 4))
    m[..., :3, :3] = euler_zyx(rot[0] * f, rot[1] * f, rot[2] * f)
    m[..., :3, 3] = np.asarray(trans, np.float64) * (f * unit)[..., None]
    m[..., 3, 3] = 1.0
    return m


def apply_offsets(local: np.ndarray, f: np.ndarray, trans, rot, unit: float,
                  joints: np.ndarray | None = None) -> np.ndarray:
    """local[..., j] <- local[..., j] @ offset(f[..., j]) in place, on ``joints`` (default: all)."""
    if joints is None:
        local[...] = local @ offset_matrices(f, trans, rot, unit)
    else:
        local[..., joints, :, :] = local[..., joints, :, :] @ offset_matrices(f[..., joints], trans, rot,
                                                                            unit)
    return local


def bind_height(skeleton: Skeleton, bind_world: np.ndarray | None = None) -> float:
    """The bind pose's height (Y extent of the joints; the largest extent if flat in Y)."""
    if bind_world is None:
        from .hierarchy import local_matrices, local_to_world

        bind_world = local_to_world(skeleton, local_matrices(
            skeleton, skeleton.rest_translation, skeleton.rest_rotation, skeleton.rest_scale))
    p = bind_world[..., :3, 3].reshape(-1, 3)
    ext = p.max(0) - p.min(0)
    return float(ext[1] if ext[1] > 1e-6 else max(ext.max(), 1.0))


# -- noise ---------------------------------------------------------------------------

@dataclass
class NoiseShake:
    """Smooth, seedable noise: per joint and axis a sum of sinusoids with random phases and
    frequencies inside [0.5, 1.5] x ``frequency`` Hz. Band-limited and C-infinity: no pops.
    """

    joints: int
    seed: int = 0
    frequency: float = 2.0
    partials: int = 4
    freqs: np.ndarray = field(init=False, repr=False)
    phases: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        rng = np.random.default_rng(self.seed)
        shape = (self.joints, 3, self.partials)
        self.freqs = 2 * np.pi * self.frequency * rng.uniform(0.5, 1.5, shape)
        self.phases = rng.uniform(0, 2 * np.pi, shape)

    def angles(self, t) -> np.ndarray:
        """(N, J, 3) values in [-1, 1] at times t (N,)."""
        t = np.atleast_1d(np.asarray(t, np.float64))
        s = np.sin(t[:, None, None, None] * self.freqs + self.phases).sum(-1)
        return s / self.partials


def rotation_offsets(angles: np.ndarray) -> np.ndarray:
    """(..., 4, 4) rotations Rz @ Ry @ Rx from (..., 3) angle vectors (x, y, z)."""
    m = np.zeros(angles.shape[:-1] + (4, 4))
    m[..., :3, :3] = euler_zyx(angles[..., 0], angles[..., 1], angles[..., 2])
    m[..., 3, 3] = 1.0
    return m


def envelope(u: float, duration: float) -> float:
    """A trigger's strength at u seconds after it starts: fade in, hold, fade out."""
    if u < 0 or u > duration or duration <= 0:
        return 0.0
    attack = min(0.12, 0.25 * duration)
    release = min(0.5, 0.5 * duration)

    def smooth(x):
        x = min(max(x, 0.0), 1.0)
        return x * x * (3 - 2 * x)

    return smooth(u / attack) * (1.0 - smooth((u - (duration - release)) / release))
