"""Morph targets: the flat layout of every node's weights, and the CPU reference of the morph.

Morph weights are an animatable property of a node, like its TRS: each node that draws a mesh
with targets owns a run of slots in one flat (S,) vector, so the sampler, the mixer's
cross-fades, masks and additive layers treat them as they treat bone channels, over the same
leading batch axis N. The morph comes before skinning (glTF): position = base + sum_t w_t d_t,
the same for normals and tangents; the vertex shader (shaders/skinned.vert) does the same sum.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _ro(a, dtype) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class MorphLayout:
    """Where each node's morph weights live in the flat (S,) weight vector."""

    slot_joint: np.ndarray  # (S,) int32: the joint (node) each slot belongs to
    rest: np.ndarray  # (S,) float64: the node's weights, else its mesh's, else 0
    start: np.ndarray  # (J,) int32: a joint's first slot (0 where it has none)
    count: np.ndarray  # (J,) int32: its number of slots (its mesh's target count)

    @classmethod
    def empty(cls, joint_count: int) -> MorphLayout:
        return build_layout(joint_count, {})

    @property
    def size(self) -> int:
        return len(self.rest)

    def slots(self, joint: int) -> slice:
        s = int(self.start[joint])
        return slice(s, s + int(self.count[joint]))


def build_layout(joint_count: int, rest_by_joint: dict[int, np.ndarray]) -> MorphLayout:
    """Slots for the joints in ``rest_by_joint`` (joint -> its default weights), in joint order."""
    start = np.zeros(joint_count, np.int32)
    count = np.zeros(joint_count, np.int32)
    rest, owner, at = [], [], 0
    for j in sorted(rest_by_joint):
        w = np.asarray(rest_by_joint[j], np.float64).reshape(-1)
        start[j], count[j] = at, len(w)
        rest.append(w)
        owner.append(np.full(len(w), j, np.int32))
        at += len(w)
    return MorphLayout(
        slot_joint=_ro(np.concatenate(owner) if owner else np.zeros(0), np.int32),
        rest=_ro(np.concatenate(rest) if rest else np.zeros(0), np.float64),
        start=_ro(start, np.int32), count=_ro(count, np.int32),
    )


@dataclass(frozen=True)
class MorphTargets:
    """A primitive's targets: (T, V, 3) float32 deltas; normals / tangents None where absent."""

    positions: np.ndarray
    normals: np.ndarray | None = None
    tangents: np.ndarray | None = None

    @property
    def count(self) -> int:
        return len(self.positions)


def apply(base: np.ndarray, deltas: np.ndarray | None, weights: np.ndarray) -> np.ndarray:
    """base (V, D) + sum_t weights[..., t] * deltas[t] -> (..., V, D) float64 (base if no deltas)."""
    base = np.asarray(base, np.float64)
    w = np.asarray(weights, np.float64)
    if deltas is None or deltas.shape[0] == 0:
        return np.broadcast_to(base, w.shape[:-1] + base.shape).copy()
    return base + np.einsum("...t,tvd->...vd", w, np.asarray(deltas, np.float64))


def morph_primitive(prim, weights: np.ndarray | None):
    """Morphed (positions, normals) of a primitive for weights (T,) or (N, T); unchanged without targets.

    Normals are left unnormalised, as the shader leaves them before skinning.
    """
    targets = prim.targets
    if targets is None or weights is None:
        return np.asarray(prim.positions, np.float64), np.asarray(prim.normals, np.float64)
    return (apply(prim.positions, targets.positions, weights),
            apply(prim.normals, targets.normals, weights))


def morph_tangents(prim, weights: np.ndarray | None) -> np.ndarray | None:
    """Morphed (..., V, 4) tangents (xyz plus the target's TANGENT deltas, w kept), or None when the
    primitive has no tangents; unnormalised, as the shader leaves them before skinning."""
    if prim.tangents is None:
        return None
    t = np.asarray(prim.tangents, np.float64)
    targets = prim.targets
    if targets is None or weights is None:
        return t.copy()
    xyz = apply(t[:, :3], targets.tangents, weights)  # (..., V, 3): the base alone without deltas
    return np.concatenate([xyz, np.broadcast_to(t[:, 3:], xyz.shape[:-1] + (1,))], axis=-1)
