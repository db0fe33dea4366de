"""A soft shadow on the ground: the character projected along the light onto the ground plane
into a small coverage map, blurred (a 2D Gaussian: a wide PCF), then laid on the floor.

The projection is one affine 4x4 (planar projection, then the rectangle's mapping to clip
space), so the caster pass reuses the mesh programs as they are (prepass, direct, static,
CPU-skinned) with ``u_view_proj`` replaced. The rectangle is the shadow of the animated bounds
plus the penumbra, no larger: on llvmpipe the floor quad's blended pixels are most of the cost.
Cost per frame: one draw at SIZE^2, one blur pass, one quad.
"""

from __future__ import annotations

import moderngl
import numpy as np

SIZE = 64  # texels of the coverage map; the blur hides its steps
STRENGTH = 0.55


def projection(light: np.ndarray, ground_y: float, center: np.ndarray, half: np.ndarray) -> np.ndarray:
    """World -> clip of the coverage map: along ``light`` (towards it, y > 0) onto y = ground_y,
    then the rectangle of half sides ``half`` (x, z) around ``center`` onto [-1, 1]^2 (x -> x, z -> y)."""
    lx, ly, lz = light / light[1]
    hx, hz = half
    m = np.zeros((4, 4))
    m[0] = [1 / hx, -lx / hx, 0, (lx * ground_y - center[0]) / hx]
    m[1] = [0, -lz / hz, 1 / hz, (lz * ground_y - center[2]) / hz]
    m[3, 3] = 1
    return m


def region(light: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """The rectangle (centre, half sides x / z, ground height) the shadow of the box (lo, hi)
    falls in on y = lo.y, grown by the penumbra."""
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    flat = corners - np.outer(corners[:, 1] - lo[1], light / light[1])
    a, b = flat[:, [0, 2]].min(axis=0), flat[:, [0, 2]].max(axis=0)
    margin = 0.08 * float(max(hi[1] - lo[1], b[0] - a[0], b[1] - a[1]))
    center = np.array([(a[0] + b[0]) / 2, lo[1], (a[1] + b[1]) / 2])
    return center, (b - a) / 2 + margin, float(lo[1])


class GroundShadow:
    def __init__(self, ctx: moderngl.Context, programs):
        self.ctx = ctx
        self.maps = [ctx.texture((SIZE, SIZE), 1, dtype="f1") for _ in range(2)]
        for t in self.maps:
            t.filter = (moderngl.LINEAR, moderngl.LINEAR)
            t.repeat_x = t.repeat_y = False
        self.fbos = [ctx.framebuffer([t]) for t in self.maps]  # coverage, blurred
        self.blur = programs.get("fullscreen.vert", "shadow_blur.frag")
        self.ground = programs.get("ground_shadow.vert", "ground_shadow.frag")
        self.blur_vao = ctx.vertex_array(self.blur, [])
        self.ground_vao = ctx.vertex_array(self.ground, [])
        self.rect = (np.zeros(3), np.ones(2), 0.0)

    def render(self, draw_casters, light: np.ndarray, lo: np.ndarray, hi: np.ndarray):
        """Coverage of what ``draw_casters(view_proj)`` draws, blurred into maps[1].

        Leaves the framebuffer and viewport as it found them."""
        ctx = self.ctx
        previous, viewport, scissor = ctx.fbo, ctx.viewport, ctx.scissor
        center, half, ground_y = region(light, lo, hi)
        self.rect = (center, half, ground_y)
        self.fbos[0].use()
        ctx.scissor = None
        ctx.viewport = (0, 0, SIZE, SIZE)
        ctx.clear(0.0, 0.0, 0.0, 1.0)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        draw_casters(projection(light, ground_y, center, half))
        self.fbos[1].use()
        self.maps[0].use(0)
        self.blur["u_source"].value = 0
        self.blur["u_texel"].value = (1.0 / SIZE, 1.0 / SIZE)
        self.blur_vao.render(moderngl.TRIANGLES, vertices=3)
        previous.use()
        ctx.viewport, ctx.scissor = viewport, scissor

    def draw(self, view_proj: np.ndarray):
        """The shadow over what is drawn already (depth tested, not written)."""
        ctx = self.ctx
        center, half, ground_y = self.rect
        prog = self.ground
        prog["u_view_proj"].write(np.ascontiguousarray(view_proj.T, np.float32))
        prog["u_center"].value = tuple(map(float, center))
        prog["u_half"].value = tuple(map(float, half))
        prog["u_ground_y"].value = float(ground_y)
        prog["u_strength"].value = STRENGTH
        prog["u_mask"].value = 0
        self.maps[1].use(0)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        ctx.fbo.depth_mask = False
        self.ground_vao.render(moderngl.TRIANGLE_STRIP, vertices=4)
        ctx.fbo.depth_mask = True
        ctx.disable(moderngl.BLEND)

    def release(self):
        for obj in (*self.fbos, *self.maps, self.blur_vao, self.ground_vao):
            obj.release()
