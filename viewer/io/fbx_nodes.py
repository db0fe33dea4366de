"""FBX nodes as the skeleton: every node a joint (parents first), ufbx's synthetic root left out,
names made unique (reader_common.unique_names)."""

from __future__ import annotations

import numpy as np

from ..anim.skeleton import Skeleton
from .reader_common import unique_names


def read_skeleton(ctx) -> Skeleton:
    """The skeleton; sets ``ctx.joint_of`` (FBX node -> joint, -1 for the synthetic root)."""
    nodes = ctx.meta["nodes"]
    names, parents = list(nodes["names"]), np.asarray(nodes["parents"], np.int64)
    n = len(names)
    if n == 0:
        ctx.fail("the file has no nodes")
    t = ctx.array("node_t", finite=True)
    r = ctx.array("node_r", finite=True)
    s = ctx.array("node_s", finite=True)
    if not len(t) == len(r) == len(s) == len(parents) == n:
        ctx.fail("node arrays of different lengths")
    if np.any((parents < -1) | (parents >= n)):
        ctx.fail("a node's parent does not exist")
    # ufbx's synthetic scene root (unnamed, identity: the axis and unit conversion went into the
    # geometry and its children) is no joint: a bone figure would draw a bone from it to the hips.
    synthetic = (parents < 0) & np.array([not nm for nm in names]) \
        & np.all(np.abs(t) < 1e-12, axis=1) & np.all(np.abs(s - 1) < 1e-12, axis=1) \
        & np.all(np.abs(np.abs(r) - [0, 0, 0, 1]) < 1e-12, axis=1)
    parents = np.where((parents >= 0) & synthetic[np.maximum(parents, 0)], -1, parents)
    order = _topological(parents)
    if order is None:
        ctx.fail("node cycle in the hierarchy")
    if not synthetic.all():
        order = order[~synthetic[order]]
    ctx.joint_of = np.full(n, -1, np.int64)
    ctx.joint_of[order] = np.arange(len(order))
    new_parents = np.where(parents[order] >= 0, ctx.joint_of[np.maximum(parents[order], 0)], -1)
    r = r / np.maximum(np.linalg.norm(r, axis=1, keepdims=True), 1e-12)
    named = [names[i] or ("RootNode" if parents[i] < 0 else f"node{i}") for i in order]
    if any(m != 0 for m in nodes.get("inherit", [])):
        ctx.warnings.append("some nodes do not inherit their parent's scale in the usual way; "
                            "ufbx compensated where it could")
    file_rank = np.argsort(np.argsort(order))  # the joints' order in the file, 0..J-1
    return Skeleton(names=tuple(unique_names(named)), parents=new_parents.astype(np.int32),
                    rest_translation=t[order], rest_rotation=r[order], rest_scale=s[order],
                    source_index=file_rank.astype(np.int32))


def _topological(parents: np.ndarray) -> np.ndarray | None:
    """Nodes ordered parents first (depth first, file order among siblings); None on a cycle."""
    n = len(parents)
    children: list[list[int]] = [[] for _ in range(n)]
    for i, p in enumerate(parents):  # load time only
        if p >= 0:
            children[p].append(i)
    order, stack = [], [i for i in range(n - 1, -1, -1) if parents[i] < 0]
    while stack:
        i = stack.pop()
        order.append(i)
        stack.extend(reversed(children[i]))
    return np.asarray(order, np.int64) if len(order) == n else None
