"""Local-to-world over a topologically ordered skeleton, one batched step per depth level."""

from __future__ import annotations

import numpy as np

from .skeleton import Skeleton
from .transform import compose


def local_matrices(skeleton: Skeleton, translation, rotation, scale) -> np.ndarray:
    """(N, J, 4, 4) local matrices from a local TRS pose; shear-carrying rest matrices kept exact."""
    local = compose(translation, rotation, scale)
    if len(skeleton.fixed_local_index):
        local[..., skeleton.fixed_local_index, :, :] = skeleton.fixed_local_matrix
    return local


def local_to_world(skeleton: Skeleton, local: np.ndarray) -> np.ndarray:
    """World matrices (..., J, 4, 4) from local ones."""
    world = np.array(local, copy=True)
    for idx, par in skeleton.levels:  # depth levels, not joints
        world[..., idx, :, :] = world[..., par, :, :] @ local[..., idx, :, :]
    return world
