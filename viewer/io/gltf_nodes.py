"""glTF nodes: their order (parents first), the skeleton every node joins, and the default scene."""

from __future__ import annotations

import numpy as np

from ..anim import quat
from ..anim.skeleton import Skeleton
from ..anim.transform import compose, decompose
from .reader_common import first_far_matrix


def _matrix_from_list(values) -> np.ndarray:
    # glTF stores matrices column-major.
    return np.asarray(values, dtype=np.float64).reshape(4, 4).T


def node_order(ctx) -> tuple[np.ndarray, np.ndarray]:
    n = len(ctx.nodes)
    parent = np.full(n, -1, np.int64)
    for i, node in enumerate(ctx.nodes):
        for c in node.children or []:
            if not isinstance(c, int) or not 0 <= c < n:
                ctx.fail(f"node {i} has child {c!r}, which does not exist")
            if c == i:
                ctx.fail(f"node cycle: node {i} is its own child")
            if parent[c] >= 0:
                ctx.fail(f"node {c} has two parents (nodes {parent[c]} and {i})")
            parent[c] = i
    # Depth-first from the roots in document order: parents before children.
    order, stack = [], [i for i in range(n - 1, -1, -1) if parent[i] < 0]
    seen = np.zeros(n, bool)
    while stack:
        i = stack.pop()
        seen[i] = True
        order.append(i)
        stack.extend(reversed(ctx.nodes[i].children or []))
    if len(order) < n:
        stuck = int(np.flatnonzero(~seen)[0])
        ctx.fail(f"node cycle: node {stuck} is its own ancestor")
    return np.asarray(order, np.int64), parent


def read_skeleton(ctx, order: np.ndarray, parent_doc: np.ndarray) -> Skeleton:
    n = len(order)
    t = np.zeros((n, 3))
    r = np.tile(quat.IDENTITY, (n, 1))
    s = np.ones((n, 3))
    fixed_idx, fixed_mat, names = [], [], []
    for j, i in enumerate(order):
        node = ctx.nodes[i]
        names.append(node.name or f"node{i}")
        if node.matrix is not None:
            m = ctx.vector(node.matrix, 16, f"node {i} matrix")
            mat = _matrix_from_list(m)
            if first_far_matrix(mat[None]) is not None:
                ctx.fail(f"node {i} matrix holds a value beyond 1e10")
            t[j], r[j], s[j] = decompose(mat)
            if not np.allclose(compose(t[j], r[j], s[j]), mat, atol=1e-6):
                fixed_idx.append(j)  # shear: keep the exact matrix
                fixed_mat.append(mat)
            continue
        if node.translation is not None:
            t[j] = ctx.vector(node.translation, 3, f"node {i} translation")
        if node.rotation is not None:
            q = ctx.vector(node.rotation, 4, f"node {i} rotation")
            if np.abs(q).max() > 1e10:  # its norm would overflow (a RuntimeWarning); a unit is expected
                ctx.fail(f"node {i} rotation holds a value beyond 1e10")
            if np.linalg.norm(q) < 1e-8:
                ctx.fail(f"node {i} rotation is a zero quaternion")
            r[j] = q / np.linalg.norm(q)
        if node.scale is not None:
            s[j] = ctx.vector(node.scale, 3, f"node {i} scale")
    parents = np.where(parent_doc[order] >= 0, 0, -1).astype(np.int32)
    has = parent_doc[order] >= 0
    parents[has] = ctx.joint_of[parent_doc[order][has]]
    return Skeleton(
        names=tuple(names), parents=parents, rest_translation=t, rest_rotation=r, rest_scale=s,
        fixed_local_index=np.asarray(fixed_idx, np.int32),
        fixed_local_matrix=np.asarray(fixed_mat, np.float64).reshape(-1, 4, 4),
        source_index=order.astype(np.int32),
    )


def default_scene_index(ctx) -> int | None:
    scenes = ctx.g.scenes or []
    if not scenes:
        return None
    s = ctx.g.scene if ctx.g.scene is not None else 0
    if not isinstance(s, int) or not 0 <= s < len(scenes):
        ctx.fail(f"default scene {s!r} does not exist")
    return s


def scene_nodes(ctx, parent_doc: np.ndarray) -> np.ndarray:
    """Boolean (nodes,) mask of the nodes the default scene draws."""
    n = len(ctx.nodes)
    si = default_scene_index(ctx)
    if si is None:
        roots = [i for i in range(n) if parent_doc[i] < 0]
    else:
        roots = list(ctx.g.scenes[si].nodes or [])
    in_scene = np.zeros(n, bool)
    for r in roots:
        if not isinstance(r, int) or not 0 <= r < n:
            ctx.fail(f"scene {si} lists node {r!r}, which does not exist")
        in_scene[r] = True
    for i in ctx.order:  # parents come first
        if parent_doc[i] >= 0 and in_scene[parent_doc[i]]:
            in_scene[i] = True
    return in_scene
