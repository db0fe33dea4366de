"""FBX skin clusters as a Skin and each primitive's joints / weights: inverse bind = the cluster's
geometry-to-bone matrix; influences reduced to four or eight (reader_common.InfluenceStats);
vertices no cluster weighs follow their mesh's node rigidly."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..anim.mesh import Skin
from .reader_common import read_only


def skin_primitives(ctx, k: int, info: dict, prims: list, corner_vertex: list):
    """(primitives with joints and weights, the Skin), or (prims, None) when no cluster has a bone."""
    bones = np.asarray(info["skin"]["bones"], np.int64)
    if not len(bones):
        return prims, None
    what = f"mesh {info['name']!r}"
    joints = np.array([ctx.joint(int(b), f"{what}: a skin cluster") for b in bones], np.int64)
    v = ctx.array("skin_v", k).astype(np.int64)
    w = ctx.array("skin_w", k, finite=True)
    c = ctx.array("skin_c", k).astype(np.int64)
    ibm = ctx.array("skin_ibm", k, finite=True)
    nv = len(ctx.array("pos", k))
    if not len(v) == len(w) == len(c) or len(ibm) != len(bones):
        ctx.fail(f"{what}: skin arrays of different lengths")
    if len(v) and (v.min() < 0 or v.max() >= nv or c.min() < 0 or c.max() >= len(bones)):
        ctx.fail(f"{what}: a skin weight names a vertex or cluster that does not exist")
    if np.any(w < 0):
        ctx.fail(f"{what} has negative skin weights")
    dense_j, dense_w = _dense_influences(ctx, what, v, c, w, nv)
    empty = (dense_w > 0).sum(1) == 0
    if np.any(empty):  # unweighted vertices stay with the mesh's node, rigidly
        slot = len(joints)
        joints = np.append(joints, ctx.joint(info["nodes"][0], "a mesh"))
        ibm = np.concatenate([ibm, np.eye(4)[None]])
        dense_j[empty, 0], dense_w[empty, 0] = slot, 1.0
    used = np.concatenate(corner_vertex) if corner_vertex else np.zeros(0, np.int64)
    # one reduction over every drawn vertex of the mesh: four influences, or eight where any needs more
    j, wt = ctx.stats.reduce(dense_j[used], dense_w[used])
    ctx.stats.unweighted_vertices += int(empty[used].sum())
    j, wt = j.astype(np.uint16), wt.astype(np.float32)
    ends = np.cumsum([len(cv) for cv in corner_vertex])
    out = [dataclasses.replace(prim, joints=read_only(pj), weights=read_only(pw))
           for prim, pj, pw in zip(prims, np.split(j, ends[:-1]), np.split(wt, ends[:-1]), strict=True)]
    skin = Skin(name=info["skin"].get("name") or info["name"], joints=joints.astype(np.int32), inverse_bind=ibm)
    return out, skin


def _dense_influences(ctx, what: str, v: np.ndarray, c: np.ndarray, w: np.ndarray, nv: int):
    """(vertex, cluster, weight) triples as dense (V, width) joint slots and weights, largest first."""
    keep = w > 0
    v, c, w = v[keep], c[keep], w[keep]
    order = np.lexsort((-w, v))
    v, c, w = v[order], c[order], w[order]
    rank = np.arange(len(v)) - np.searchsorted(v, v)
    width = max(int(rank.max()) + 1 if len(rank) else 1, 1)
    ctx.budget.charge(nv * width * 16, f"{what}'s skin weights")  # one vertex weighed by every cluster
    dense_j = np.zeros((nv, width), np.int64)
    dense_w = np.zeros((nv, width))
    dense_j[v, rank], dense_w[v, rank] = c, w
    return dense_j, dense_w
