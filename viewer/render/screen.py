"""Drawing posed copies of a model into viewports of the window, anti-aliased as `shot` is.

The scene is drawn into a multisampled offscreen target (render.offscreen, the same
one `shot` uses) the size of the window's framebuffer, then resolved onto the
window with one blit; the UI draws over it afterwards, unsampled.
"""

from __future__ import annotations

import moderngl

from .offscreen import Offscreen


class SceneTarget:
    """The window's multisampled scene buffer, remade when the size or the sample count changes."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.target: Offscreen | None = None
        self.key = None

    def get(self, size: tuple[int, int], samples: int) -> Offscreen | None:
        """The target for (size, samples); None when samples <= 1 (draw straight to the window)."""
        if samples <= 1:
            self.release()
            return None
        if self.key != (size, samples):
            self.release()
            self.target = Offscreen(self.ctx, (max(size[0], 1), max(size[1], 1)), samples)
            self.key = (size, samples)
        return self.target if self.target.samples else None

    def release(self):
        if self.target is not None:
            self.target.release()
        self.target, self.key = None, None


def draw_views(ctx: moderngl.Context, renderer, framebuffer_size, poses, viewports, camera, options, ground,
               background, target: Offscreen | None = None):
    """Clear, then draw each pose in its viewport (x, y, w, h), scissored to it; through ``target``
    (resolved onto the window) when one is given."""
    fw, fh = framebuffer_size
    (target.fbo if target is not None else ctx.screen).use()
    ctx.viewport = (0, 0, fw, fh)
    ctx.scissor = None
    ctx.clear(*background, 1.0)
    for pose, vp in zip(poses, viewports, strict=True):
        ctx.viewport = vp
        ctx.scissor = vp
        renderer.draw(pose, camera, vp[2] / max(vp[3], 1), options, ground=ground)
    ctx.scissor = None
    ctx.viewport = (0, 0, fw, fh)
    if target is not None:
        ctx.copy_framebuffer(ctx.screen, target.fbo)  # the multisample resolve
        ctx.screen.use()
    ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)  # the UI draws next
