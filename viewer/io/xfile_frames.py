"""DirectX .x frames: the hierarchy depth first (parents before children) and its skeleton; meshes are
collected with the frame that carries them (a mesh outside any frame gets a node of its own)."""

from __future__ import annotations

import numpy as np

from ..anim.skeleton import Skeleton
from ..anim.transform import compose, decompose
from .reader_common import first_far_matrix, unique_names
from .xfile_objects import XObject, XRef

MIRROR = np.diag([1.0, 1.0, -1.0, 1.0])


def to_viewer_matrix(rows: np.ndarray) -> np.ndarray:
    """A .x matrix (16 numbers, row-major, row vectors, left-handed) in the viewer's convention."""
    m = np.asarray(rows, np.float64).reshape(-1, 4, 4)
    return MIRROR @ np.swapaxes(m, -1, -2) @ MIRROR


def read_frames(ctx) -> None:
    def add(name: str, parent: int, matrix: np.ndarray) -> int:
        ctx.names.append(name)
        ctx.parents.append(parent)
        ctx.locals.append(matrix)
        return len(ctx.names) - 1

    stack = [(r, -1) for r in reversed(ctx.roots) if r.type in ("Frame", "Mesh")]
    while stack:  # depth first: parents before children
        obj, parent = stack.pop()
        if obj.type == "Mesh":  # a mesh outside any frame gets a node of its own
            node = add(obj.name or f"mesh{len(ctx.mesh_objects)}", parent, np.eye(4))
            ctx.mesh_objects.append((node, obj))
            continue
        matrix = np.eye(4)
        for ftm in obj.objects("FrameTransformMatrix"):
            if len(ftm.nums) < 16:
                ctx.fail(f"FrameTransformMatrix of frame {obj.name!r} has {len(ftm.nums)} numbers, not 16")
            matrix = to_viewer_matrix(ftm.nums[:16])[0]
        node = add(obj.name or f"frame{len(ctx.names)}", parent, matrix)
        kids = []
        for child in obj.children:
            if isinstance(child, XObject) and child.type in ("Frame", "Mesh"):
                if child.type == "Mesh":
                    ctx.mesh_objects.append((node, child))
                else:
                    kids.append((child, node))
            elif isinstance(child, XRef):
                ref = ctx.named.get(child.name)
                if ref is not None and ref.type == "Mesh":
                    ctx.mesh_objects.append((node, ref))
            elif isinstance(child, XObject) and child.type != "FrameTransformMatrix":
                ctx.warn_once(f"frame:{child.type}", f"skipped unknown data object {child.type!r} in a frame")
        stack.extend(reversed(kids))
    ctx.names = unique_names(ctx.names)  # duplicate frame names: keep both, the later renamed


def build_skeleton(ctx) -> Skeleton:
    mats = np.array(ctx.locals).reshape(-1, 4, 4)
    if not len(mats):
        ctx.fail("no frames and no meshes in the file")
    if (far := first_far_matrix(mats)) is not None:
        ctx.fail(f"FrameTransformMatrix of frame {ctx.names[far]!r} holds a value beyond 1e10 or not finite")
    t, r, s = decompose(mats)
    exact = np.abs(compose(t, r, s) - mats).max(axis=(1, 2)) <= 1e-6 * np.maximum(1, np.abs(mats).max(axis=(1, 2)))
    fixed = np.flatnonzero(~exact)
    return Skeleton(names=tuple(ctx.names), parents=np.array(ctx.parents, np.int32), rest_translation=t,
                    rest_rotation=r, rest_scale=s, fixed_local_index=fixed.astype(np.int32),
                    fixed_local_matrix=mats[fixed])
