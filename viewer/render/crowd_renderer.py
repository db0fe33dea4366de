"""Drawing a crowd: one palette texture for every visible instance, per primitive one instanced
skinning pass (transform feedback) and one draw, whatever the number of characters.

Designed for a software rasteriser (llvmpipe) as much as for a GPU: each vertex of each
instance is skinned exactly once (the draw's index buffer would otherwise re-run the skinning
per index), and the CPU uploads one texture per frame. Culling happened before: only visible
instances are in the palette array, packed from row 0.
"""

from __future__ import annotations

import weakref

import moderngl
import numpy as np

from ..anim.mesh_lod import cluster_lod
from .camera import OrbitCamera
from .gpu_mesh import FORMATS, upload_primitive
from .renderer import ModelRenderer, RenderOptions, _set, _set_matrix

# what the skinning pass captures per vertex: 8 floats, 12 where the primitive has vertex colours
CAPTURE = ("v_world", "v_normal", "v_uv")
CAPTURE_COLOR = (*CAPTURE, "v_color")


class CrowdPrimitive:
    """One skinned primitive's crowd buffers: the capture of up to ``capacity`` instances and the
    index buffer that draws them all (the triangles repeated, offset by V per instance)."""

    def __init__(self, ctx: moderngl.Context, gp, programs, capacity: int):
        self.gp, self.capacity = gp, capacity
        self.colored = gp.source.colors is not None
        defines = {"CROWD_COLOR": True} if self.colored else {}
        self.skin_prog = programs.get("crowd_skin.vert", None, defines,
                                      varyings=CAPTURE_COLOR if self.colored else CAPTURE)
        self.draw_prog = programs.get("crowd_draw.vert", "crowd.frag", defines)
        v = gp.vertex_count
        self.skinned = ctx.buffer(reserve=capacity * v * (48 if self.colored else 32), dynamic=True)
        idx = np.ascontiguousarray(gp.source.indices, np.uint32)
        offsets = (np.arange(capacity, dtype=np.uint32) * np.uint32(v))[:, None]
        self.indices = ctx.buffer((idx[None, :] + offsets).astype(np.uint32).tobytes())
        color = ("in_color",) if self.colored else ()
        # the record's stride: past the weights, eight-influence records carry JOINTS_1 / WEIGHTS_1
        # (the crowd skins with 4) and a file's tangents (the crowd's fast look has no normal maps)
        tail = sum(4 * int(FORMATS[a][0]) for a in gp.attributes[6:])
        self.skin_vao = ctx.vertex_array(self.skin_prog, [
            (gp.vbo, "3f 3f 2f " + ("4f" if self.colored else "16x") + " 4i 4f"
             + (f" {tail}x" if tail else ""), "in_position", "in_normal",
             "in_uv", *color, "in_joints", "in_weights")])
        self.draw_vao = ctx.vertex_array(self.draw_prog, [
            (self.skinned, "3f 3f 2f" + (" 4f" if self.colored else ""), "in_position", "in_normal", "in_uv",
             *color)], index_buffer=self.indices, index_element_size=4)

    def skin(self, instances: int, first: int = 0):
        """Skin ``instances`` instances whose palettes start at row ``first``."""
        self.skin_prog["palette_tex"].value = 0
        self.skin_prog["u_first"].value = first
        self.skin_vao.transform(self.skinned, moderngl.POINTS, vertices=self.gp.vertex_count, instances=instances)

    def draw(self, instances: int):
        self.draw_vao.render(moderngl.TRIANGLES, vertices=instances * self.gp.index_count)

    def release(self):
        for obj in (self.skin_vao, self.draw_vao, self.skinned, self.indices):
            obj.release()


class CrowdRenderer:
    """Draws (M, K, 4, 4) world-space palettes of one skinned model (linear-blend skinning)."""

    def __init__(self, ctx: moderngl.Context, model, capacity: int, max_texture_size: int | None = None,
                 lod: bool = True):
        if not model.skins:
            raise ValueError("a crowd needs a skinned model")
        limit = int(ctx.info["GL_MAX_TEXTURE_SIZE"])
        joints = len(model.skins[0].joints)
        if capacity > limit or 4 * joints > limit:
            raise ValueError(f"{capacity} instances of {joints} joints exceed this GL's {limit}-texel textures")
        self.ctx, self.model, self.capacity, self.joints = ctx, model, capacity, joints
        # materials, textures, the grid and the lights as the single-character renderer has them
        self.base = ModelRenderer(ctx, model, max_texture_size=max_texture_size)
        self.palette = None
        self.prims, self.lod_sources, self.lod_prims = [], [], []
        try:
            self._upload(lod)
        except BaseException:  # what was made goes with it (the base's programs too)
            self.release()
            raise

    def _upload(self, lod: bool):
        ctx, capacity = self.ctx, self.capacity
        self.palette = ctx.texture((4 * self.joints, capacity), 4, dtype="f4")
        self.palette.filter = (moderngl.NEAREST, moderngl.NEAREST)
        skinned = [gp for mesh, prims in self.base.meshes if mesh.skin == 0 for gp in prims]
        for gp in skinned:
            self.prims.append(CrowdPrimitive(ctx, gp, self.base.programs, capacity))
        # the coarse copies for distant instances (anim/mesh_lod.py), uploaded once
        for gp in skinned if lod else ():
            self.lod_sources.append(upload_primitive(ctx, cluster_lod(gp.source)))
            self.lod_prims.append(CrowdPrimitive(ctx, self.lod_sources[-1], self.base.programs, capacity))

    def upload(self, palettes: np.ndarray) -> int:
        """palettes (M, K, 4, 4) float32 -> rows 0..M-1 of the palette texture; returns M."""
        m = min(len(palettes), self.capacity)
        if m:
            cols = np.ascontiguousarray(np.swapaxes(palettes[:m], -1, -2), np.float32)  # columns, for mat4()
            self.palette.write(cols, viewport=(0, 0, 4 * self.joints, m))
        return m

    def draw(self, palettes: np.ndarray, camera: OrbitCamera, aspect: float, options: RenderOptions,
             ground: tuple[np.ndarray, np.ndarray] | None = None, near: int | None = None):
        """Clear, the ground grid, then the instances of ``palettes`` into the bound framebuffer:
        the first ``near`` (default all) with the full mesh, the others with the coarse one."""
        ctx = self.ctx
        ctx.clear(*options.background, 1.0)
        ctx.enable(moderngl.DEPTH_TEST)
        view_proj = camera.view_projection(aspect)
        if options.grid and ground is not None:
            self.base._draw_grid(view_proj, *ground)
        m = self.upload(palettes)
        if not m:
            return
        near = m if near is None or not self.lod_prims else min(near, m)
        passes = [(p, near, 0) for p in self.prims] + [(p, m - near, near) for p in self.lod_prims]
        passes = [x for x in passes if x[1] > 0]
        self.palette.use(0)
        for prim, count, first in passes:
            prim.skin(count, first)
        ctx.wireframe = options.wireframe
        for prim, count, _ in passes:
            prog = prim.draw_prog
            _set_matrix(prog, "u_view_proj", view_proj)
            _set(prog, "u_eye", tuple(camera.eye()))
            self.base._set_lights(prog, camera)
            self.base._set_material(prog, prim.gp.material)
            prim.draw(count)
        ctx.wireframe = False
        ctx.disable(moderngl.CULL_FACE)

    def release(self):
        """Every GL object of the crowd and its base renderer; safe to call twice."""
        for p in (*self.prims, *self.lod_prims, *self.lod_sources):
            p.release()
        self.prims, self.lod_prims, self.lod_sources = [], [], []
        if self.palette is not None:
            self.palette.release()
        self.base.release()


class HeadlessCrowd:
    """A crowd renderer and an offscreen target on the process's EGL context (shots, frames, the
    bench); it owns both, released as a ``HeadlessView`` is (``release``, ``with``, or collected)."""

    def __init__(self, model, size: tuple[int, int], capacity: int, samples: int = 4,
                 max_texture_size: int | None = None, ctx: moderngl.Context | None = None, lod: bool = True):
        from .context import shared_context
        from .headless import release_all
        from .offscreen import Offscreen

        self.ctx = ctx or shared_context()
        self.size = size
        self.target = Offscreen(self.ctx, size, samples)
        try:
            self.target.use()  # a bound framebuffer also makes transform feedback work on EGL
            self.renderer = CrowdRenderer(self.ctx, model, capacity, max_texture_size, lod)
        except BaseException:
            self.target.release()
            raise
        self._finalizer = weakref.finalize(self, release_all, self.renderer, self.target)

    def draw(self, palettes, camera: OrbitCamera, options: RenderOptions, ground=None, near: int | None = None):
        self.target.use()
        self.ctx.viewport = (0, 0, *self.size)
        self.renderer.draw(palettes, camera, self.size[0] / self.size[1], options, ground, near)

    def read_rgb(self) -> np.ndarray:
        return self.target.read_rgb()

    def release(self):
        self._finalizer()

    def __enter__(self) -> HeadlessCrowd:
        return self

    def __exit__(self, *exc) -> None:
        self.release()
