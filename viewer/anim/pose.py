"""The per-frame pipeline in one place: sample -> local matrices -> world -> palettes.

Pure numpy over a leading batch axis N (times or characters).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .clip import Clip
from .hierarchy import local_matrices, local_to_world
from .mesh import Skin
from .sampling import LocalPose, sample
from .skeleton import Skeleton
from .skinning import palette


@dataclass
class Pose:
    local: LocalPose  # t (N,J,3), r (N,J,4), s (N,J,3)
    world: np.ndarray  # (N, J, 4, 4) float64
    palettes: list[np.ndarray]  # per skin (N, K, 4, 4) float32


def evaluate(skeleton: Skeleton, skins: list[Skin], clip: Clip | None, times, mode: str = "auto") -> Pose:
    """Pose at ``times`` of ``clip`` (None: the rest pose)."""
    local = sample(clip, skeleton, times, mode)
    mats = local_matrices(skeleton, local.translation, local.rotation, local.scale)
    world = local_to_world(skeleton, mats)
    return Pose(local=local, world=world,
                palettes=[palette(world, s.joints, s.inverse_bind) for s in skins])
