"""Drawing posed copies of a model into viewports of the window, anti-aliased as `shot` is.

The scene is drawn into an offscreen target (render.offscreen, the same one `shot` uses,
multisampled or not) the size of the window's framebuffer, resolved into the target's
single-sampled image and copied onto the window; the UI draws over it afterwards, unsampled.
The image stays in the target: a frame that shows the same scene is that image copied again
(``SceneTarget.present``), one blit instead of a 4x draw (Xbot at 1280x720 on llvmpipe:
about 190 ms).
"""

from __future__ import annotations

import moderngl

from .offscreen import Offscreen


class SceneTarget:
    """The window's scene buffer, remade when the size or the sample count changes, and the key
    (app.scene_key) of the scene image it holds."""

    def __init__(self, ctx: moderngl.Context, screen=None):
        self.ctx = ctx
        self.screen = screen if screen is not None else ctx.screen  # where the image goes (tests: an fbo)
        self.target: Offscreen | None = None
        self.key = None
        self.shown: bytes | None = None  # the scene the resolved image is of; None: nothing kept

    def get(self, size: tuple[int, int], samples: int) -> Offscreen:
        """The target for (size, samples); samples <= 1: single-sampled."""
        samples = samples if samples > 1 else 0
        if self.key != (size, samples):
            self.release()
            self.target = Offscreen(self.ctx, (max(size[0], 1), max(size[1], 1)), samples)
            self.key = (size, samples)
        return self.target

    def present(self, key: bytes | None) -> bool:
        """Copy the kept image onto the screen when it is of the scene ``key``; False otherwise."""
        if key is None or key != self.shown or self.target is None:
            return False
        self.ctx.copy_framebuffer(self.screen, self.target.resolved)
        self.screen.use()
        return True

    def forget(self):
        """The kept image no longer matches any scene (another model, other GL objects)."""
        self.shown = None

    def release(self):
        if self.target is not None:
            self.target.release()
        self.target, self.key, self.shown = None, None, None


def draw_views(ctx: moderngl.Context, renderer, framebuffer_size, poses, viewports, camera, options, ground,
               background, target: Offscreen | None = None, screen=None):
    """Clear, then draw each pose in its viewport (x, y, w, h), scissored to it; through ``target``
    (resolved, then copied onto ``screen``, the window's by default) when one is given."""
    fw, fh = framebuffer_size
    screen = screen if screen is not None else ctx.screen
    (target.fbo if target is not None else screen).use()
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
        if target.samples:
            ctx.copy_framebuffer(target.resolved, target.fbo)  # the multisample resolve, kept
        ctx.copy_framebuffer(screen, target.resolved)
        screen.use()
    ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)  # the UI draws next
