"""What plays, baked: the engine's final pose as local TRS keys at chosen times (`viewer export`, the
notebook's browser driver). Everything the engine adds on top of the clips (IK, the shake, springs)
is in the keys, so any glTF player replays it without the engine."""

from __future__ import annotations

import numpy as np

from ..errors import UsageError


def bake(engine, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """Local T (F,J,3), R (F,J,4), S (F,J,3) of the engine's final world matrices at ``times`` and the
    morph weights (F, S) in the skeleton's slots (None without morph targets): everything the engine
    adds on top of the clips (IK, the shake, springs, hand-set weights) is in them."""
    from ..anim import quat
    from ..anim.transform import decompose

    skel = engine.model.skeleton
    poses = [engine.pose_at(float(t)) for t in times]
    world = np.concatenate([p.world for p in poses])  # (F, J, 4, 4)
    parent_world = np.where((skel.parents >= 0)[None, :, None, None], world[:, np.maximum(skel.parents, 0)],
                            np.eye(4))
    local = np.linalg.inv(parent_world) @ world
    t, r, s = decompose(local)
    flips = np.sum(r[1:] * r[:-1], axis=-1) < 0  # keys on one hemisphere: LINEAR slerps the short way
    sign = np.concatenate([np.ones((1, r.shape[1])), np.where(np.cumsum(flips, axis=0) % 2, -1.0, 1.0)])
    rest = skel.morph.rest
    weights = np.asarray([rest if p.morph_weights is None else p.morph_weights[0] for p in poses]) \
        if len(rest) else None
    return t, quat.normalize(r * sign[..., None]), s, weights


def export_times(engine, fps: float, duration: float | None) -> np.ndarray:
    if fps <= 0:
        raise UsageError("--fps must be positive")
    a, b = engine.span()
    if duration is not None:
        if duration <= 0:
            raise UsageError("--seconds must be positive")
        a, b = (a if np.isfinite(a) else 0.0), (a if np.isfinite(a) else 0.0) + duration
    if not (np.isfinite(a) and np.isfinite(b)) or b <= a:
        return np.array([0.0 if not np.isfinite(a) else a])
    n = int(round((b - a) * fps)) + 1
    return np.linspace(a, b, max(n, 2))
