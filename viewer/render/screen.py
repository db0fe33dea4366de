"""Drawing posed copies of a model into viewports of the window's default framebuffer."""

from __future__ import annotations

import moderngl


def draw_views(ctx: moderngl.Context, renderer, framebuffer_size, poses, viewports, camera, options, ground,
               background):
    """Clear the window, then draw each pose in its viewport (x, y, w, h), scissored to it."""
    fw, fh = framebuffer_size
    ctx.screen.use()
    ctx.viewport = (0, 0, fw, fh)
    ctx.scissor = None
    ctx.clear(*background, 1.0)
    for pose, vp in zip(poses, viewports, strict=True):
        ctx.viewport = vp
        ctx.scissor = vp
        renderer.draw(pose, camera, vp[2] / max(vp[3], 1), options, ground=ground)
    ctx.scissor = None
    ctx.viewport = (0, 0, fw, fh)
    ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)  # the UI draws next
