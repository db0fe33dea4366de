"""Bounds of a model over a clip, for framing the camera and placing the ground."""

from __future__ import annotations

import numpy as np

from .morph import apply
from .pose import evaluate
from .skinning import cpu_skin
from .transform import transform_points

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
    lo, hi = np.full((len(times), 3), np.inf), np.full((len(times), 3), -np.inf)
    for mesh in model.meshes:
        if not mesh.in_scene:
            continue
        for prim in mesh.primitives:
            step = max(1, prim.vertex_count // points)
            pos = prim.positions[::step]
            if prim.targets is not None and mesh.target_count:  # (N, V, 3): one morph per time
                w = pose.morph_weights[:, model.skeleton.morph.slots(mesh.node)]
                pos = apply(pos, prim.targets.positions[:, ::step], w)
            if mesh.skin is not None and prim.skinned:
                p, _ = cpu_skin(pos, prim.joints[::step], prim.weights[::step], pose.palettes[mesh.skin])
            else:
                p = transform_points(pose.world[:, mesh.node, None], pos if pos.ndim == 3 else pos[None])
            p = np.broadcast_to(p, (len(times),) + p.shape[-2:])
            lo = np.minimum(lo, p.min(1))
            hi = np.maximum(hi, p.max(1))
    if not np.all(np.isfinite(lo)):  # nothing drawn: the joints instead
        pts = pose.world[..., :3, 3]
        lo, hi = pts.min(1), pts.max(1)
    return lo, hi
