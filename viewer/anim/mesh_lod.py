"""A coarser copy of a skinned primitive for characters far from the camera (vertex clustering).

Vertices are grouped by a grid cell of the bind pose, their dominant joint and a coarse UV
cell, so a cluster never spans two bones (an arm is not welded to a hip) or a texture seam;
each cluster keeps one of its own vertices (its skin weights stay a real vertex's), triangles
whose corners fall into fewer than three clusters vanish. Rossignac and Borrel's clustering:
no quality metric, but one pass of numpy, and at a crowd's distance the difference is a few
pixels.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .mesh import Primitive


def cluster_lod(prim: Primitive, cells: int = 48, uv_cells: int = 12) -> Primitive:
    """``prim`` with its vertices clustered on a grid of ``cells`` along its longest side."""
    pos = np.asarray(prim.positions, np.float64)
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    size = max(float((hi - lo).max()), 1e-9) / cells
    key = [np.floor((pos - lo) / size).astype(np.int64)]
    if prim.joints is not None:
        key.append(np.asarray(prim.joints[:, :1], np.int64))  # weights are sorted: the first dominates
    if prim.texcoords is not None:
        key.append(np.floor(np.asarray(prim.texcoords, np.float64) * uv_cells).astype(np.int64))
    _, first, cluster = np.unique(np.concatenate(key, axis=1), axis=0, return_index=True, return_inverse=True)
    cluster = cluster.reshape(-1)
    tris = cluster[np.asarray(prim.indices, np.int64).reshape(-1, 3)]
    keep = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])
    tris = np.unique(tris[keep], axis=0)  # a triangle kept twice over is drawn once
    pick = lambda a: None if a is None else np.ascontiguousarray(a[first])  # noqa: E731
    return replace(prim, positions=pick(prim.positions), normals=pick(prim.normals),
                   indices=np.ascontiguousarray(tris.reshape(-1), np.uint32), texcoords=pick(prim.texcoords),
                   colors=pick(prim.colors), joints=pick(prim.joints), weights=pick(prim.weights),
                   tangents=pick(prim.tangents))
