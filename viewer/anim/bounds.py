"""Bounds of a model over a clip, for framing the camera and placing the ground."""

from __future__ import annotations

import numpy as np

from .deform import Deformer
from .pose import evaluate

MAX_POINTS_PER_MESH = 2000


def animated_bounds(model, clip, samples: int = 12, mode: str = "auto") -> tuple[np.ndarray, np.ndarray]:
    """(min, max) of every drawn vertex (morphed) over ``samples`` evenly spaced times of ``clip``.

    Vertices are subsampled on large meshes; the poses are one batched evaluation.
    """
    if clip is None or clip.duration <= clip.start:
        times = np.array([0.0 if clip is None else clip.start])
    else:
        times = np.linspace(clip.start, clip.duration, samples)
    lo, hi = posed_extents(model, clip, times, mode)
    return lo.min(0), hi.max(0)


def posed_extents(model, clip, times, mode: str = "auto",
                  points: int = MAX_POINTS_PER_MESH) -> tuple[np.ndarray, np.ndarray]:
    """Per time (N, 3) min and max of the drawn vertices (morphed, then skinned), at most ``points`` of
    each primitive; the joints' positions where nothing is drawn."""
    times = np.atleast_1d(np.asarray(times, np.float64))
    pose = evaluate(model.skeleton, model.skins, clip, times, mode)
    return Deformer(model, pose).extents(points)
