"""DirectX .x SkinWeights: one skin per mesh, influences densified per vertex and reduced to four;
vertices no bone weighs follow their mesh's frame."""

from __future__ import annotations

import numpy as np

from ..anim.mesh import Skin
from .model_checks import invertible
from .xfile_frames import to_viewer_matrix
from .xfile_objects import XObject


def read_skin(ctx, mesh: XObject, node: int, nv: int, vpos: np.ndarray, what: str, skins: list):
    weights_objs = mesh.objects("SkinWeights")
    if not weights_objs:
        return None, None, None
    index = {n: i for i, n in enumerate(ctx.names)}
    bones, ibms, rows = [], [], []
    for sw in weights_objs:
        name = sw.strings[0] if sw.strings else None
        n = sw.nums
        label = f"SkinWeights {name!r}"
        if not len(n):
            ctx.fail(f"{label} has no data")
        count = ctx.count(n[0], f"{label} weight count", (len(n) - 17) // 2)
        idx = ctx.indices(n[1:1 + count], nv, f"{label}: vertex index ({what} has {nv} vertices)")
        w = n[1 + count:1 + 2 * count]
        if np.any(w < 0):
            ctx.fail(f"{label} has negative weights")
        if name not in index:
            ctx.warn_once(f"bone:{name}", f"{label} names frame {name!r}, which does not exist; ignored")
            continue
        slot = len(bones)
        bones.append(index[name])
        ibms.append(to_viewer_matrix(n[1 + 2 * count:17 + 2 * count])[0])
        rows.append(np.stack([idx, np.full(count, slot), w], axis=1))
    if not bones:
        return None, None, None
    trip = np.concatenate(rows) if rows else np.zeros((0, 3))
    trip = trip[trip[:, 2] > 0]
    # dense per original vertex: rank each (vertex, bone) pair within its vertex
    order = np.lexsort((-trip[:, 2], trip[:, 0]))
    trip = trip[order]
    v = trip[:, 0].astype(np.int64)
    starts = np.searchsorted(v, np.arange(nv))
    rank = np.arange(len(v)) - starts[v]
    width = max(int(rank.max()) + 1 if len(rank) else 1, 1)
    dense_j = np.zeros((nv, width), np.int64)
    dense_w = np.zeros((nv, width))
    dense_j[v, rank] = trip[:, 1].astype(np.int64)
    dense_w[v, rank] = trip[:, 2]
    nonzero = (dense_w > 0).sum(1)
    empty = nonzero == 0
    if np.any(empty[vpos]):
        # Vertices no bone weights follow the mesh's own frame rigidly instead of collapsing.
        slot = len(bones)
        bones.append(node)
        ibms.append(None)
        dense_j[empty, 0] = slot
        dense_w[empty, 0] = 1.0
    joints, weights = ctx.stats.reduce(dense_j[vpos], dense_w[vpos])
    ctx.stats.unweighted_vertices += int(empty[vpos].sum())
    ibm = np.stack([m if m is not None else _inverse_rest_world(ctx, node) for m in ibms])
    skins.append(Skin(name=mesh.name or ctx.names[node], joints=np.array(bones, np.int32), inverse_bind=ibm))
    return len(skins) - 1, joints, weights


def _inverse_rest_world(ctx, node: int) -> np.ndarray:
    m = np.eye(4)
    j = node
    while j >= 0:
        m = ctx.locals[j] @ m
        j = ctx.parents[j]
    return np.linalg.inv(m) if invertible(m[None])[0] else np.eye(4)
