"""Geometry clean-up shared by the readers: triangle lists, normals, the 4- or 8-influence rule."""

from __future__ import annotations

import numpy as np


def triangle_list(indices: np.ndarray, mode: int) -> np.ndarray:
    """Indices of a TRIANGLES (4), TRIANGLE_STRIP (5) or TRIANGLE_FAN (6) primitive as a list."""
    if mode == 4:
        return indices
    n = len(indices) - 2
    if n <= 0:
        return np.zeros(0, indices.dtype)
    k = np.arange(n)
    if mode == 5:  # every other strip triangle is flipped to keep the winding
        even = k % 2 == 0
        a = indices[k]
        b = np.where(even, indices[k + 1], indices[k + 2])
        c = np.where(even, indices[k + 2], indices[k + 1])
    else:
        a = np.full(n, indices[0])
        b, c = indices[k + 1], indices[k + 2]
    return np.stack([a, b, c], axis=1).reshape(-1)


def unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(n > 1e-20, v / np.where(n > 1e-20, n, 1.0), np.array([0.0, 1.0, 0.0]))


def smooth_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals of a triangle list (for files that carry none)."""
    tri = indices.reshape(-1, 3)
    p = positions[tri]
    face = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])  # length = 2 * area
    acc = np.zeros_like(positions, dtype=np.float64)
    for corner in range(3):
        np.add.at(acc, tri[:, corner], face)
    return unit(acc)


def top4_normalized(joints: np.ndarray, weights: np.ndarray):
    """``top_k_normalized`` with k = 4."""
    return top_k_normalized(joints, weights, 4)


def top_k_normalized(joints: np.ndarray, weights: np.ndarray, k: int):
    """Reduce (V, 4n) influences to the k largest, sorted largest first, summing to 1.

    Returns joints (V, k), weights (V, k), the number of vertices whose weights
    did not already sum to 1 (within 1e-3), and the number with no weight at all
    (bound to joint 0 with weight 1, so they follow the skin instead of collapsing).
    """
    order = np.argsort(-weights, axis=1, kind="stable")[:, :k]
    w = np.take_along_axis(weights, order, 1)
    j = np.take_along_axis(joints, order, 1)
    if w.shape[1] < k:
        pad = k - w.shape[1]
        w = np.pad(w, ((0, 0), (0, pad)))
        j = np.pad(j, ((0, 0), (0, pad)))
    full_sum = weights.sum(axis=1)
    total = w.sum(axis=1)
    empty = total <= 0
    off = (np.abs(full_sum - 1.0) > 1e-3) & ~empty
    first = np.eye(1, k)[0]
    w = np.where(empty[:, None], first, w / np.where(empty, 1.0, total)[:, None])
    j = np.where(w > 0, j, 0)
    return j, w, int(off.sum()), int(empty.sum())
