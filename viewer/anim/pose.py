"""The per-frame pipeline, written once: local TRS -> local matrices -> (procedural offsets)
-> world -> (secondary motion on world) -> palettes.

Pure numpy over a leading batch axis N (times or characters). This is the
reference definition: the engine (one character, every feature), the crowd
(N characters) and ``evaluate`` (one clip at N times) all run it, and the
compiled crowd kernel is tested against it.
"""

from __future__ import annotations

from collections.abc import Callable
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
    local: LocalPose | None  # t (N,J,3), r (N,J,4), s (N,J,3); None from the compiled kernel
    world: np.ndarray  # (N, J, 4, 4) float64
    palettes: list[np.ndarray]  # per skin (N, K, 4, 4) float32
    morph_weights: np.ndarray | None = None  # (N, S) in skeleton.morph's slots; None: the rest weights


def pose_from_local(skeleton: Skeleton, skins: list[Skin], local: LocalPose,
                    on_local: Callable[[np.ndarray], None] | None = None,
                    on_world: Callable[[np.ndarray], None] | None = None) -> Pose:
    """The pipeline from local TRS on. ``on_local`` edits the (N, J, 4, 4) local matrices in place
    (the shake, noise); ``on_world`` edits the world matrices in place (springs)."""
    mats = local_matrices(skeleton, local.translation, local.rotation, local.scale)
    if on_local is not None:
        on_local(mats)
    world = local_to_world(skeleton, mats)
    if on_world is not None:
        on_world(world)
    return Pose(local=local, world=world, palettes=[palette(world, s.joints, s.inverse_bind) for s in skins],
                morph_weights=local.weights)


def evaluate(skeleton: Skeleton, skins: list[Skin], clip: Clip | None, times, mode: str = "auto") -> Pose:
    """Pose at ``times`` of ``clip`` (None: the rest pose)."""
    return pose_from_local(skeleton, skins, sample(clip, skeleton, times, mode))
