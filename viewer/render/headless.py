"""Headless rendering: an EGL context, an offscreen target and a model renderer together."""

from __future__ import annotations

import numpy as np

from ..anim.pose import Pose
from .camera import OrbitCamera
from .context import headless_context
from .offscreen import Offscreen
from .renderer import ModelRenderer, RenderOptions


class HeadlessView:
    def __init__(self, model, size: tuple[int, int] = (1280, 720), samples: int = 4,
                 palette: str = "auto", ctx=None, max_texture_size: int | None = None):
        self.ctx = ctx or headless_context()
        self.size = size
        self.target = Offscreen(self.ctx, size, samples)
        self.target.use()  # a bound framebuffer also makes transform feedback work on EGL
        self.renderer = ModelRenderer(self.ctx, model, palette=palette, max_texture_size=max_texture_size)

    @property
    def aspect(self) -> float:
        return self.size[0] / self.size[1]

    def draw(self, pose: Pose, camera: OrbitCamera, options: RenderOptions, ground=None, index: int = 0):
        self.target.use()
        self.ctx.viewport = (0, 0, *self.size)
        self.renderer.draw(pose, camera, self.aspect, options, ground=ground, index=index)

    def render(self, pose: Pose, camera: OrbitCamera, options: RenderOptions, ground=None,
               index: int = 0) -> np.ndarray:
        self.draw(pose, camera, options, ground, index)
        return self.target.read_rgb()

    def release(self):
        self.renderer.release()
        self.target.release()
