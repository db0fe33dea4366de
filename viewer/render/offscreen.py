"""An offscreen colour + depth target with optional MSAA, and reading it back."""

from __future__ import annotations

import moderngl
import numpy as np


class Offscreen:
    def __init__(self, ctx: moderngl.Context, size: tuple[int, int], samples: int = 4):
        self.ctx, self.size = ctx, size
        samples = min(samples, int(ctx.info.get("GL_MAX_SAMPLES", 0) or 0)) if samples > 1 else 0
        self.samples = samples
        self.color = self.depth = self.fbo = self.resolved_color = self.resolved = None
        try:
            self.color = ctx.renderbuffer(size, 4, samples=samples)
            self.depth = ctx.depth_renderbuffer(size, samples=samples)
            self.fbo = ctx.framebuffer([self.color], self.depth)
            if samples:
                self.resolved_color = ctx.renderbuffer(size, 4)
                self.resolved = ctx.framebuffer([self.resolved_color])
            else:
                self.resolved = self.fbo
        except BaseException:  # e.g. a size beyond this GL's limit: nothing made stays behind
            self.release()
            raise

    def use(self):
        self.fbo.use()

    def read_rgb(self) -> np.ndarray:
        """(H, W, 3) uint8, first row at the top."""
        if self.samples:
            self.ctx.copy_framebuffer(self.resolved, self.fbo)
        w, h = self.size
        data = self.resolved.read(components=3, alignment=1)
        return np.frombuffer(data, np.uint8).reshape(h, w, 3)[::-1]

    def release(self):
        for obj in (self.resolved, self.resolved_color, self.fbo, self.color, self.depth):
            if obj is not None:
                obj.release()


def save_png(rgb: np.ndarray, path) -> None:
    from PIL import Image

    Image.fromarray(np.ascontiguousarray(rgb)).save(path, compress_level=1)
