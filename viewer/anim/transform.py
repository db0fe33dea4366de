"""TRS <-> 4x4 matrices, and the project's one matrix convention.

Convention (the only place it is defined): matrices act on column vectors,
``p' = M @ [x, y, z, 1]``, translation in ``M[:3, 3]``, and a local matrix is
``T @ R @ S``. pyrr's matrix44 helpers build the transposed (row-vector)
layout; ``from_pyrr`` / ``to_pyrr`` are the single crossing point.
"""

from __future__ import annotations

import numpy as np

from . import quat


def compose(t: np.ndarray, r: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Local matrices (..., 4, 4) = T @ R @ S from t (..., 3), r (..., 4 xyzw), s (..., 3)."""
    t = np.asarray(t)
    out = np.empty(t.shape[:-1] + (4, 4))
    out[..., :3, :3] = quat.to_matrix(r) * np.asarray(s)[..., None, :]
    out[..., :3, 3] = t
    out[..., 3, :3] = 0.0
    out[..., 3, 3] = 1.0
    return out


def decompose(m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Translation, rotation (xyzw) and scale of affine matrices (..., 4, 4).

    A negative determinant is carried by a negative x scale. Shear cannot be
    represented and is dropped; callers that need exactness keep the matrix.
    """
    m = np.asarray(m, dtype=np.float64)
    t = m[..., :3, 3].copy()
    basis = m[..., :3, :3]
    s = np.linalg.norm(basis, axis=-2)
    det = np.linalg.det(basis)
    s[..., 0] = np.where(det < 0, -s[..., 0], s[..., 0])
    safe = np.where(np.abs(s) > 1e-12, s, 1.0)
    rot = basis / safe[..., None, :]
    return t, quat.from_matrix(rot), s


def translation(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    m = np.broadcast_to(np.eye(4), v.shape[:-1] + (4, 4)).copy()
    m[..., :3, 3] = v
    return m


def transform_points(m: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Apply (..., 4, 4) matrices to points (..., 3)."""
    return np.einsum("...ij,...j->...i", m[..., :3, :3], p) + m[..., :3, 3]


def from_pyrr(m: np.ndarray) -> np.ndarray:
    """A pyrr matrix44 (row-vector layout) in this project's column-vector convention."""
    return np.swapaxes(np.asarray(m, dtype=np.float64), -1, -2)


def to_pyrr(m: np.ndarray) -> np.ndarray:
    """A column-vector matrix in pyrr's row-vector layout."""
    return np.swapaxes(np.asarray(m), -1, -2)
