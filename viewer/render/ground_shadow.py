"""A soft shadow on the ground: the character projected along the light onto the ground plane
into a small coverage map, blurred (a separable Gaussian: a wide PCF), then laid on the floor.

The projection is one affine 4x4 (planar projection, then the square's mapping to clip space),
so the caster pass reuses the mesh programs as they are (prepass, direct, static, CPU-skinned)
with ``u_view_proj`` replaced. Cost per frame: one draw at SIZE^2, two blur passes, one quad.
"""

from __future__ import annotations

import moderngl
import numpy as np

SIZE = 128  # texels of the coverage map; the blur hides its steps
STRENGTH = 0.55


def projection(light: np.ndarray, ground_y: float, center: np.ndarray, half: float) -> np.ndarray:
    """World -> clip of the coverage map: along ``light`` (towards it, y > 0) onto y = ground_y,
    then the square of side 2 * half around ``center`` onto [-1, 1]^2 (x -> x, z -> y)."""
    lx, ly, lz = light / light[1]
    m = np.zeros((4, 4))
    m[0] = [1 / half, -lx / half, 0, (lx * ground_y - center[0]) / half]
    m[1] = [0, -lz / half, 1 / half, (lz * ground_y - center[2]) / half]
    m[3, 3] = 1
    return m


class GroundShadow:
    def __init__(self, ctx: moderngl.Context, programs):
        self.ctx = ctx
        self.maps = [ctx.texture((SIZE, SIZE), 1, dtype="f1") for _ in range(2)]
        for t in self.maps:
            t.filter = (moderngl.LINEAR, moderngl.LINEAR)
            t.repeat_x = t.repeat_y = False
        self.fbos = [ctx.framebuffer([t]) for t in self.maps]
        self.blur = programs.get("fullscreen.vert", "shadow_blur.frag")
        self.ground = programs.get("ground_shadow.vert", "ground_shadow.frag")
        self.blur_vao = ctx.vertex_array(self.blur, [])
        self.ground_vao = ctx.vertex_array(self.ground, [])
        self.square = (np.zeros(3), 1.0, 0.0)

    def region(self, light: np.ndarray, lo: np.ndarray, hi: np.ndarray):
        """The square the shadow of the bounds (lo, hi) falls in, with room for the penumbra."""
        height = float(hi[1] - lo[1])
        shift = np.array([light[0], 0.0, light[2]]) / light[1] * -height / 2  # the shadow of the middle
        center = (lo + hi) / 2 + shift
        half = 0.5 * float(max(hi[0] - lo[0], hi[2] - lo[2])) + height * float(np.hypot(light[0], light[2])
                                                                                / light[1]) / 2
        half = half * 1.25 + 0.08 * height
        return np.array([center[0], lo[1], center[2]]), half, float(lo[1])

    def render(self, draw_casters, light: np.ndarray, lo: np.ndarray, hi: np.ndarray):
        """Coverage of what ``draw_casters(view_proj)`` draws, blurred into maps[0].

        Leaves the framebuffer and viewport as it found them."""
        ctx = self.ctx
        previous, viewport, scissor = ctx.fbo, ctx.viewport, ctx.scissor
        center, half, ground_y = self.region(light, lo, hi)
        self.square = (center, half, ground_y)
        self.fbos[0].use()
        ctx.scissor = None
        ctx.viewport = (0, 0, SIZE, SIZE)
        ctx.clear(0.0, 0.0, 0.0, 1.0)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        draw_casters(projection(light, ground_y, center, half))
        for src, dst, step in ((0, 1, (1.0 / SIZE, 0.0)), (1, 0, (0.0, 1.0 / SIZE))):
            self.fbos[dst].use()
            self.maps[src].use(0)
            self.blur["u_source"].value = 0
            self.blur["u_step"].value = step
            self.blur_vao.render(moderngl.TRIANGLES, vertices=3)
        previous.use()
        ctx.viewport, ctx.scissor = viewport, scissor

    def draw(self, view_proj: np.ndarray):
        """The shadow over what is drawn already (depth tested, not written)."""
        ctx = self.ctx
        center, half, ground_y = self.square
        prog = self.ground
        prog["u_view_proj"].write(np.ascontiguousarray(view_proj.T, np.float32))
        prog["u_center"].value = tuple(map(float, center))
        prog["u_half"].value = float(half)
        prog["u_ground_y"].value = float(ground_y)
        prog["u_strength"].value = STRENGTH
        prog["u_mask"].value = 0
        self.maps[0].use(0)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        ctx.fbo.depth_mask = False
        self.ground_vao.render(moderngl.TRIANGLE_STRIP, vertices=4)
        ctx.fbo.depth_mask = True
        ctx.disable(moderngl.BLEND)

    def release(self):
        for obj in (*self.fbos, *self.maps, self.blur_vao, self.ground_vao):
            obj.release()
