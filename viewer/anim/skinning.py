"""Bone palettes and the CPU skinning reference that the GPU shader must match."""

from __future__ import annotations

import numpy as np


def palette(world: np.ndarray, joints: np.ndarray, inverse_bind: np.ndarray) -> np.ndarray:
    """Skinning matrices (..., K, 4, 4) float32: world[joints] @ inverse_bind, contiguous for upload."""
    m = world[..., joints, :, :] @ inverse_bind
    return np.ascontiguousarray(m, dtype=np.float32)


def limit_influences(joints: np.ndarray, weights: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Keep the k largest of the 4 or 8 weights per vertex, renormalised (rigid skinning at k = 1)."""
    if not 1 <= k <= 8:
        raise ValueError(f"influence limit {k}: expected 1 to 8")
    order = np.argsort(-weights, axis=-1, kind="stable")
    w = np.take_along_axis(weights, order, -1).copy()
    j = np.take_along_axis(joints, order, -1).copy()
    w[..., k:] = 0.0
    total = w.sum(-1, keepdims=True)
    w = np.where(total > 0, w / np.where(total > 0, total, 1.0), w)
    return j, w


def blend_matrices(palette: np.ndarray, joints: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Per-vertex blended skinning matrices (..., V, 4, 4) = sum_i w_i * palette[j_i]."""
    pal = np.asarray(palette, dtype=np.float64)
    gathered = pal[..., joints, :, :]  # (..., V, 4, 4, 4)
    return np.einsum("...vi,...vijk->...vjk", np.asarray(weights, np.float64), gathered)


def cpu_skin(positions: np.ndarray, joints: np.ndarray, weights: np.ndarray, palette: np.ndarray,
             normals: np.ndarray | None = None):
    """Linear blend skinning: positions (V,3), joints (V,4 or 8) int, weights (V,4 or 8), palette (...,K,4,4).

    Returns skinned positions (..., V, 3) and, if given, normals (..., V, 3)
    transformed by the cofactor of the blended matrix (correct under
    non-uniform scale) and normalised.
    """
    m = blend_matrices(palette, joints, weights)
    # positions (V, 3) or batched (..., V, 3) (morphed per pose)
    p = np.einsum("...vij,...vj->...vi", m[..., :3, :3], np.asarray(positions, np.float64)) + m[..., :3, 3]
    if normals is None:
        return p, None
    basis = m[..., :3, :3]
    n = np.einsum("...vij,...vj->...vi", cofactor3(basis), np.asarray(normals, np.float64))
    n *= np.where(np.linalg.det(basis) < 0, -1.0, 1.0)[..., None]  # mirrored: keep facing out
    length = np.linalg.norm(n, axis=-1, keepdims=True)
    n = np.where(length > 1e-20, n / np.where(length > 1e-20, length, 1.0), 0.0)
    return p, n


def cofactor3(a: np.ndarray) -> np.ndarray:
    """Cofactor matrices (det * inverse transpose) of (..., 3, 3): the normal matrix without a divide."""
    c0 = np.cross(a[..., :, 1], a[..., :, 2])
    c1 = np.cross(a[..., :, 2], a[..., :, 0])
    c2 = np.cross(a[..., :, 0], a[..., :, 1])
    return np.stack([c0, c1, c2], axis=-1)


def dual_quaternions(palette: np.ndarray) -> np.ndarray:
    """Per-joint (real, dual, scale) rows (..., K, 3, 4) float32 for dual-quaternion skinning.

    Each palette matrix is split as T @ R @ S: R and T become a unit dual
    quaternion (real = r, dual = 0.5 * (t, 0) * r), S is kept apart and blended
    linearly, so uniformly scaled rigs still skin correctly.
    """
    from . import quat
    from .transform import decompose

    t, r, s = decompose(np.asarray(palette, np.float64))
    t4 = np.concatenate([t, np.zeros(t.shape[:-1] + (1,))], axis=-1)
    dual = 0.5 * quat.multiply(t4, r)
    s4 = np.concatenate([s, np.zeros(s.shape[:-1] + (1,))], axis=-1)
    return np.ascontiguousarray(np.stack([r, dual, s4], axis=-2), dtype=np.float32)


def _blend_dual_quaternions(joints, weights, dq):
    """Per-vertex (real, dual, scale), blended in the first influence's hemisphere and normalised."""
    dq = np.asarray(dq, np.float64)
    g = dq[..., joints, :, :]  # (..., V, 4, 3, 4)
    w = np.asarray(weights, np.float64)
    first = g[..., 0:1, 0, :]
    sign = np.where(np.sum(g[..., 0, :] * first, axis=-1) < 0, -1.0, 1.0)
    ws = w * sign
    real = np.einsum("...vi,...vij->...vj", ws, g[..., 0, :])
    dual = np.einsum("...vi,...vij->...vj", ws, g[..., 1, :])
    scale = np.einsum("...vi,...vij->...vj", w, g[..., 2, :])[..., :3]
    length = np.linalg.norm(real, axis=-1, keepdims=True)
    return real / length, dual / length, scale


def cpu_skin_dqs(positions, joints, weights, dq, normals=None):
    """Dual-quaternion skinning reference, the same arithmetic as the DQS vertex shader."""
    from . import quat

    real, dual, scale = _blend_dual_quaternions(joints, weights, dq)
    p = np.asarray(positions, np.float64) * scale
    rv, rw = real[..., :3], real[..., 3:]
    t = 2.0 * (rw * dual[..., :3] - dual[..., 3:] * rv + np.cross(rv, dual[..., :3]))
    out = quat.rotate(real, p) + t
    if normals is None:
        return out, None
    n = quat.rotate(real, np.asarray(normals, np.float64) / scale)
    return out, n / np.linalg.norm(n, axis=-1, keepdims=True)


def unit_vectors(v: np.ndarray) -> np.ndarray:
    """Each vector of the last axis at length 1; a zero-length one stays zero (a degenerate normal)."""
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(length > 1e-20, v / np.where(length > 1e-20, length, 1.0), 0.0)


def skin_tangents(tangents, joints, weights, palette) -> np.ndarray:
    """Linear blend skinning of (..., V, 4) tangents: xyz by the blended matrix (a direction in the
    surface moves with it, no cofactor), normalised; w flipped where the matrix mirrors, so the
    bitangent cross(n, t) * w still follows the surface (as skinned.vert)."""
    basis = blend_matrices(palette, joints, weights)[..., :3, :3]
    t = np.asarray(tangents, np.float64)
    xyz = np.einsum("...vij,...vj->...vi", basis, t[..., :3])
    w = t[..., 3:] * np.where(np.linalg.det(basis) < 0, -1.0, 1.0)[..., None]
    return np.concatenate([unit_vectors(xyz), np.broadcast_to(w, xyz.shape[:-1] + (1,))], axis=-1)


def skin_tangents_dqs(tangents, joints, weights, dq) -> np.ndarray:
    """Dual-quaternion skinning of (..., V, 4) tangents: scaled, rotated, normalised; w flipped
    where the blended scale mirrors (decompose keeps a mirror as a negative scale)."""
    from . import quat

    real, _, scale = _blend_dual_quaternions(joints, weights, dq)
    t = np.asarray(tangents, np.float64)
    xyz = quat.rotate(real, t[..., :3] * scale)
    w = t[..., 3:] * np.where(np.prod(scale, axis=-1) < 0, -1.0, 1.0)[..., None]
    return np.concatenate([unit_vectors(xyz), np.broadcast_to(w, xyz.shape[:-1] + (1,))], axis=-1)
