"""Drawing posed copies of a model into viewports of the window, through a multisampled target.

The scene is drawn into an MSAA colour + depth target of the framebuffer's size (kept between
frames, remade on resize), then resolved onto the default framebuffer, where the UI draws next:
the window antialiases as `viewer shot` does, whatever MSAA the window system offers.
"""

from __future__ import annotations

import moderngl

from .offscreen import Offscreen

WINDOW_SAMPLES = 4


class ScreenTarget:
    """The window's multisampled scene target for one context."""

    def __init__(self, ctx: moderngl.Context, samples: int):
        self.ctx, self.samples = ctx, samples
        self.target: Offscreen | None = None

    def begin(self, size: tuple[int, int]):
        """Bind a target of ``size`` (the default framebuffer when samples < 2)."""
        if self.samples < 2:
            self.ctx.screen.use()
            return
        if self.target is None or self.target.size != tuple(size):
            if self.target is not None:
                self.target.release()
            self.target = Offscreen(self.ctx, tuple(size), self.samples)
        self.target.use()

    def resolve(self):
        """The antialiased picture onto the default framebuffer, bound for the UI."""
        if self.samples >= 2 and self.target is not None:
            # resolve into a single-sampled buffer of the same format first: llvmpipe's resolve
            # straight onto the window's framebuffer (another format) takes a slow path
            self.ctx.copy_framebuffer(self.target.resolved, self.target.fbo)
            self.ctx.copy_framebuffer(self.ctx.screen, self.target.resolved)
        self.ctx.screen.use()

    def release(self):
        if self.target is not None:
            self.target.release()
            self.target = None


_targets: dict[tuple[int, int], ScreenTarget] = {}


def screen_target(ctx: moderngl.Context, samples: int = WINDOW_SAMPLES) -> ScreenTarget:
    key = (id(ctx), samples)
    if key not in _targets:
        _targets[key] = ScreenTarget(ctx, samples)
    return _targets[key]


def draw_views(ctx: moderngl.Context, renderer, framebuffer_size, poses, viewports, camera, options, ground,
               background, samples: int = WINDOW_SAMPLES):
    """Clear the window, then draw each pose in its viewport (x, y, w, h), scissored to it."""
    fw, fh = framebuffer_size
    target = screen_target(ctx, samples)
    target.begin((max(fw, 1), max(fh, 1)))
    ctx.viewport = (0, 0, fw, fh)
    ctx.scissor = None
    ctx.clear(*background, 1.0)
    for pose, vp in zip(poses, viewports, strict=True):
        ctx.viewport = vp
        ctx.scissor = vp
        renderer.draw(pose, camera, vp[2] / max(vp[3], 1), options, ground=ground)
    ctx.scissor = None
    ctx.viewport = (0, 0, fw, fh)
    target.resolve()
    ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)  # the UI draws next
