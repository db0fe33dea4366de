"""Headless rendering: a model renderer and an offscreen target on the process's EGL context."""

from __future__ import annotations

import weakref

import numpy as np

from ..anim.pose import Pose
from .camera import OrbitCamera
from .context import shared_context
from .offscreen import Offscreen
from .renderer import ModelRenderer, RenderOptions


def release_all(*owners) -> None:
    """Release each owner of GL objects in turn (a finalizer's target: it must not hold the view)."""
    for owner in owners:
        owner.release()


class HeadlessView:
    """One model drawn offscreen at one size, on ``ctx`` (default: ``render.context.shared_context``).

    The view owns its renderer and target: ``release`` (or ``close``, or the end of a ``with``
    block) frees their GL objects, and a view dropped without that frees them when it is
    garbage-collected; the context itself stays for the next view."""

    def __init__(self, model, size: tuple[int, int] = (1280, 720), samples: int = 4,
                 palette: str = "auto", ctx=None, max_texture_size: int | None = None):
        self.ctx = ctx or shared_context()
        self.size = size
        self.target = Offscreen(self.ctx, size, samples)
        try:
            self.target.use()  # a bound framebuffer also makes transform feedback work on EGL
            self.renderer = ModelRenderer(self.ctx, model, palette=palette, max_texture_size=max_texture_size)
        except BaseException:
            self.target.release()
            raise
        self._finalizer = weakref.finalize(self, release_all, self.renderer, self.target)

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

    @property
    def released(self) -> bool:
        return not self._finalizer.alive

    def release(self):
        """Free the view's GL objects (once; later calls do nothing)."""
        self._finalizer()

    close = release

    def __enter__(self) -> HeadlessView:
        return self

    def __exit__(self, *exc) -> None:
        self.release()
