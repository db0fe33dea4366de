"""Local-to-world over a topologically ordered skeleton, one batched step per depth level."""

from __future__ import annotations

import numpy as np

from .skeleton import Skeleton
from .transform import compose


def local_matrices(skeleton: Skeleton, translation, rotation, scale, out=None) -> np.ndarray:
    """(N, J, 4, 4) local matrices from a local TRS pose; shear-carrying rest matrices kept exact."""
    local = compose(translation, rotation, scale, out=out)
    if len(skeleton.fixed_local_index):
        local[..., skeleton.fixed_local_index, :, :] = skeleton.fixed_local_matrix
    return local


def local_to_world(skeleton: Skeleton, local: np.ndarray, root: np.ndarray | None = None,
                   out: np.ndarray | None = None) -> np.ndarray:
    """World matrices (..., J, 4, 4); ``root`` (..., 4, 4) optionally places every root joint."""
    world = np.array(local, copy=True) if out is None else out
    if out is not None:
        world[...] = local
    if root is not None:
        roots = np.flatnonzero(skeleton.parents < 0)
        world[..., roots, :, :] = np.asarray(root)[..., None, :, :] @ local[..., roots, :, :]
    for idx, par in skeleton.levels:  # depth levels, not joints
        world[..., idx, :, :] = world[..., par, :, :] @ local[..., idx, :, :]
    return world
