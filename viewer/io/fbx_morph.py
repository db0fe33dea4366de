"""FBX blend shapes as morph targets, as glTF's are: each channel of a mesh's blend deformers is one
target (its full shape's sparse offsets made dense per primitive vertex; normals where the shape has
them), named after the channel, its rest weight (DeformPercent / 100) the default; an animated
DeformPercent is a weights channel of the mesh's node (fbx_animations)."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..anim.morph import MorphTargets
from .reader_common import f32, unique_names


def read_targets(ctx, k: int, info: dict, prims: list, corner_vertex: list):
    """(primitives with their targets, target names, rest weights); prims unchanged without shapes."""
    shapes = info.get("blend_shapes", [])
    if not shapes:
        return prims, (), np.zeros(0)
    what = f"mesh {info['name']!r}"
    nv = len(ctx.array("pos", k))
    used = sum(len(cv) for cv in corner_vertex)
    with_normals = any(ctx.has("shape_n", k, b) for b in range(len(shapes)))
    ctx.budget.charge(len(shapes) * (nv + used) * 3 * (8 + 4) * (2 if with_normals else 1),
                      f"{what}'s {len(shapes)} blend shapes")
    positions = np.zeros((len(shapes), nv, 3))
    normals = np.zeros((len(shapes), nv, 3)) if with_normals else None
    for b, shape in enumerate(shapes):
        v = ctx.array("shape_v", k, b).astype(np.int64)
        p = ctx.array("shape_p", k, b, finite=True)
        if len(v) != len(p) or len(v) and (v.min() < 0 or v.max() >= nv):
            ctx.fail(f"{what}: blend shape {shape['name']!r} offsets a vertex that does not exist")
        positions[b, v] = p
        if normals is not None and ctx.has("shape_n", k, b):
            normals[b, v] = ctx.array("shape_n", k, b, finite=True)
        if shape.get("in_betweens"):
            ctx.warnings.append(f"{what}: blend shape {shape['name']!r} has {shape['in_betweens']} in-between "
                                "shapes; only its full shape is used")
    out = []
    for prim, cv in zip(prims, corner_vertex, strict=True):
        targets = MorphTargets(positions=f32(positions[:, cv]),
                               normals=None if normals is None else f32(normals[:, cv]))
        out.append(dataclasses.replace(prim, targets=targets))
    names = tuple(unique_names(s["name"] or f"target {i}" for i, s in enumerate(shapes)))
    weights = np.clip(np.nan_to_num(np.array([float(s["weight"]) for s in shapes])), -1e3, 1e3)
    return out, names, weights

