"""The widget's first camera: the one ``viewer.render`` uses for the same clip, size and angles
(api.camera_for), as the plain numbers three.js's PerspectiveCamera takes."""

from __future__ import annotations

import numpy as np


def camera_state(character, clip: str | None, size: tuple[int, int], yaw: float = 25.0, pitch: float = 12.0,
                 distance: float | None = None) -> dict:
    """{eye, target, fov (vertical, degrees), near, far, floor (the ground's height), extent}."""
    from ..api import camera_for

    model = character.model
    base = model.clip(clip) if clip is not None else (model.clips[0] if model.clips else None)
    camera, (lo, hi) = camera_for(model, base, size, yaw, pitch, distance)
    return {"eye": [float(v) for v in camera.eye()], "target": [float(v) for v in camera.target],
            "fov": float(camera.fov_y), "near": float(camera.near), "far": float(camera.far),
            "floor": float(lo[1]), "extent": float(np.max(np.asarray(hi) - np.asarray(lo)))}
