"""Measures of one model that several checks share, computed once: rest pose, bounds, humanoid slots."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..anim.bounds import animated_bounds
from ..anim.retarget import rest_world


@dataclass
class Facts:
    rest: np.ndarray  # (J, 4, 4) rest-pose world matrices
    lo: np.ndarray  # rest bounds of what is drawn (the joints when nothing is)
    hi: np.ndarray
    humanoid: object | None  # playback.bone_map.Humanoid when the skeleton maps as one
    keep: np.ndarray | None  # the skinned part of the skeleton (bone_map's skin_keep)
    names: tuple[str, ...]  # the skeleton's joint names
    joints: np.ndarray  # skin_joints(model)

    @property
    def height(self) -> float:
        return float(self.hi[1] - self.lo[1])

    @property
    def size(self) -> float:
        """The rest bounds' diagonal: the scale every distance is judged against."""
        return float(np.linalg.norm(self.hi - self.lo))


def skin_joints(model) -> np.ndarray:
    """The joints any skin binds, each once (skins may share joints); empty without skins."""
    if not model.skins:
        return np.zeros(0, np.int64)
    return np.unique(np.concatenate([s.joints for s in model.skins]))


def gather(model) -> Facts:
    from ..playback.bone_map import analyse
    from ..playback.motion import skin_keep

    rest = rest_world(model.skeleton)
    lo, hi = animated_bounds(model, None)
    keep = skin_keep(model)
    humanoid = analyse(model.skeleton, keep)
    if humanoid.problems or "hips" not in humanoid.joints:
        humanoid = None
    return Facts(rest=rest, lo=np.asarray(lo, float), hi=np.asarray(hi, float), humanoid=humanoid, keep=keep,
                 names=model.skeleton.names, joints=skin_joints(model))
