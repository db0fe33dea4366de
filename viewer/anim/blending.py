"""Blending local poses in TRS space, batched over a leading axis N.

- ``mix``: weighted sum of layers with per-joint weights, rotations brought to
  the first layer's hemisphere, normalised; where the total weight is below 1
  the rest pose fills the remainder, so a fading layer never flashes a T-pose.
- ``override``: a masked layer replacing the pose where its weight is 1.
- ``add``: an additive layer (a clip minus its reference pose) on top.

Morph weights (``LocalPose.weights``) blend linearly in all three, each slot with its node's
weight, so a mask over a subtree masks the morphs of the meshes drawn inside it.
"""

from __future__ import annotations

import numpy as np

from . import quat
from .sampling import LocalPose
from .skeleton import Skeleton


def _w(weight, n: int, j: int) -> np.ndarray:
    """A scalar, per-joint (J,), per-instance (N, 1) or (N, J) weight as (N, J, 1)."""
    w = np.asarray(weight, dtype=np.float64)
    return np.broadcast_to(w, (n, j))[..., None]


def _slot_w(w: np.ndarray, skeleton: Skeleton | None) -> np.ndarray:
    """(N, J, 1) joint weights -> (N, S) weights of the morph slots those joints own."""
    if skeleton is None:
        return w[:, :1, 0]  # a weight the same for every joint
    return w[:, skeleton.morph.slot_joint, 0]


def _morph_mix(poses: list[LocalPose], ws: list[np.ndarray], rest_w: np.ndarray, norm: np.ndarray,
               skeleton: Skeleton) -> np.ndarray | None:
    if any(p.weights is None for p in poses):
        return None
    slot = skeleton.morph.slot_joint
    out = rest_w[:, slot, 0] * skeleton.morph.rest
    for pose, w in zip(poses, ws, strict=True):
        out = out + w[:, slot, 0] * pose.weights
    return out / norm[:, slot, 0]


def mix(poses: list[LocalPose], weights: list, skeleton: Skeleton) -> LocalPose:
    """Weighted blend of ``poses`` (each (N, J, .)); weights scalars, (J,), (N, 1) or (N, J)."""
    if not poses:
        raise ValueError("mix: no poses to blend")
    n, j = poses[0].translation.shape[:2]
    ws = [_w(w, n, j) for w in weights]
    total = sum(ws)
    rest_w = np.maximum(0.0, 1.0 - total)
    t = rest_w * skeleton.rest_translation
    s = rest_w * skeleton.rest_scale
    ref = poses[0].rotation
    r = rest_w * quat.align_hemisphere(np.broadcast_to(skeleton.rest_rotation, ref.shape), ref)
    for pose, w in zip(poses, ws, strict=True):
        t = t + w * pose.translation
        s = s + w * pose.scale
        r = r + w * quat.align_hemisphere(pose.rotation, ref)
    norm = total + rest_w
    return LocalPose(t / norm, quat.normalize(r), s / norm, _morph_mix(poses, ws, rest_w, norm, skeleton))


def override(base: LocalPose, layer: LocalPose, weight, skeleton: Skeleton | None = None) -> LocalPose:
    """Move ``base`` toward ``layer`` by ``weight`` per joint (a mask times the layer weight).

    ``skeleton`` maps a per-joint weight onto the morph slots (needed only for a per-joint weight)."""
    n, j = base.translation.shape[:2]
    w = _w(weight, n, j)
    r = quat.slerp(base.rotation, layer.rotation, w[..., 0])
    morph = None
    if base.weights is not None and layer.weights is not None:
        morph = base.weights + _slot_w(w, skeleton) * (layer.weights - base.weights)
    return LocalPose(base.translation + w * (layer.translation - base.translation), r,
                     base.scale + w * (layer.scale - base.scale), morph)


def add(base: LocalPose, layer: LocalPose, reference: LocalPose, weight,
        skeleton: Skeleton | None = None) -> LocalPose:
    """Additive layer: base + weight * (layer - reference), per channel.

    translation adds the difference, rotation multiplies base by the delta
    conj(ref) * layer raised to the weight, scale multiplies by the ratio^weight.
    """
    n, j = base.translation.shape[:2]
    w = _w(weight, n, j)
    delta = quat.multiply(quat.conjugate(reference.rotation), layer.rotation)
    delta = quat.align_hemisphere(delta, quat.IDENTITY)
    ident = np.broadcast_to(quat.IDENTITY, delta.shape)
    r = quat.normalize(quat.multiply(base.rotation, quat.slerp(ident, delta, w[..., 0])))
    safe = np.abs(reference.scale) > 1e-12
    ratio = np.where(safe, np.abs(layer.scale) / np.where(safe, np.abs(reference.scale), 1.0), 1.0)
    s = base.scale * ratio ** w  # magnitudes only: a mirroring scale is not additive
    morph = None
    if base.weights is not None and layer.weights is not None and reference.weights is not None:
        morph = base.weights + _slot_w(w, skeleton) * (layer.weights - reference.weights)
    return LocalPose(base.translation + w * (layer.translation - reference.translation), r, s, morph)
