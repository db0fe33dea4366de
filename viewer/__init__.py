"""viewer: a skinned-character viewer and its Python API.

    import viewer
    model = viewer.load("CesiumMan.glb")
    pose = model.pose(clip=0, time=0.5, shake={"amplitude": 0.3})
    image = viewer.render(model, pose, size=(640, 480))

The API (viewer.api) loads on first use, so ``import viewer`` stays cheap: no
numba, no GL.
"""

from __future__ import annotations

__all__ = ["load", "render"]


def load(path):
    """Load any supported model file (.glb, .gltf, .x) as a viewer.api.Character."""
    from .api import load as _load

    return _load(path)


def render(character, pose, size=(640, 480), **options):
    """Draw a pose headless: (height, width, 3) uint8 (see viewer.api.render)."""
    from .api import render as _render

    return _render(character, pose, size, **options)
