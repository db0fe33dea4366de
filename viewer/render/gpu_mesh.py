"""Primitives and textures uploaded once; per frame only palettes and uniforms change."""

from __future__ import annotations

from dataclasses import dataclass, field

import moderngl
import numpy as np

from ..anim.mesh import Primitive

ATTRS = ("in_position", "in_normal", "in_uv", "in_color", "in_joints", "in_weights")


@dataclass
class GpuPrimitive:
    vbo: moderngl.Buffer
    ibo: moderngl.Buffer
    index_count: int
    vertex_count: int
    material: int | None
    vaos: dict  # program id -> VertexArray
    # CPU-side data kept for --cpu-skinning re-uploads
    source: Primitive
    skinned_vbo: moderngl.Buffer | None = None  # the skinning pass's output: (V, 6) float32
    skinned_vaos: dict = field(default_factory=dict)  # program id -> VertexArray over skinned_vbo

    def vao(self, ctx: moderngl.Context, program: moderngl.Program,
            indexed: bool = True) -> moderngl.VertexArray:
        """The vertex array for ``program``; ``indexed=False`` walks vertices in order (capture)."""
        key = (program.glo, indexed)
        vao = self.vaos.get(key)
        if vao is None:
            names = [a for a in ATTRS if a in program]
            fmt = {"in_position": "3f", "in_normal": "3f", "in_uv": "2f", "in_color": "4f",
                   "in_joints": "4i", "in_weights": "4f"}
            layout = " ".join(fmt[a] if a in names else _skip(fmt[a]) for a in ATTRS)
            vao = ctx.vertex_array(program, [(self.vbo, layout, *names)],
                                   index_buffer=self.ibo if indexed else None, index_element_size=4)
            self.vaos[key] = vao
        return vao

    def skinned_draw_vao(self, ctx: moderngl.Context, program: moderngl.Program) -> moderngl.VertexArray:
        """Draws the skinning pass's output with ``program``, uv and colour from the bind-pose buffer."""
        if self.skinned_vbo is None:
            self.skinned_vbo = ctx.buffer(reserve=self.vertex_count * 24, dynamic=True)
        vao = self.skinned_vaos.get(program.glo)
        if vao is None:
            skinned = [a for a in ("in_position", "in_normal") if a in program]
            rest = [a for a in ATTRS[2:] if a in program]
            fmt = {"in_uv": "2f", "in_color": "4f", "in_joints": "4i", "in_weights": "4f"}
            layout = " ".join(["24x"] + [fmt[a] if a in rest else _skip(fmt[a]) for a in ATTRS[2:]])
            content = [(self.skinned_vbo, " ".join("3f" if a in skinned else "12x" for a in ATTRS[:2]), *skinned)]
            if rest:
                content.append((self.vbo, layout, *rest))
            vao = ctx.vertex_array(program, content, index_buffer=self.ibo, index_element_size=4)
            self.skinned_vaos[program.glo] = vao
        return vao

    def skinned_points_vao(self, ctx: moderngl.Context, program: moderngl.Program) -> moderngl.VertexArray:
        """The skinning pass's output positions in vertex order (no index buffer): vertex splats."""
        key = ("points", program.glo)
        vao = self.skinned_vaos.get(key)
        if vao is None:
            self.skinned_draw_vao(ctx, program)  # makes the output buffer
            vao = ctx.vertex_array(program, [(self.skinned_vbo, "3f 12x", "in_position")])
            self.skinned_vaos[key] = vao
        return vao

    def release(self):
        for v in self.vaos.values():
            v.release()
        for v in self.skinned_vaos.values():
            v.release()
        if self.skinned_vbo is not None:
            self.skinned_vbo.release()
        self.vbo.release()
        self.ibo.release()


def _skip(fmt: str) -> str:
    n = int(fmt[0])
    return f"{4 * n}x"


def interleave(prim: Primitive, positions=None, normals=None) -> np.ndarray:
    """One interleaved float32/int32 record per vertex (defaults where the file has none)."""
    v = prim.vertex_count
    rec = np.zeros(v, dtype=[("p", "<f4", 3), ("n", "<f4", 3), ("uv", "<f4", 2), ("c", "<f4", 4),
                             ("j", "<i4", 4), ("w", "<f4", 4)])
    rec["p"] = prim.positions if positions is None else positions
    rec["n"] = prim.normals if normals is None else normals
    if prim.texcoords is not None:
        rec["uv"] = prim.texcoords
    rec["c"] = 1.0 if prim.colors is None else prim.colors
    if prim.joints is not None:
        rec["j"] = prim.joints
        rec["w"] = prim.weights
    else:
        rec["w"] = (1.0, 0.0, 0.0, 0.0)
    return rec


def upload_primitive(ctx: moderngl.Context, prim: Primitive, dynamic: bool = False) -> GpuPrimitive:
    vbo = ctx.buffer(interleave(prim).tobytes(), dynamic=dynamic)
    ibo = ctx.buffer(np.ascontiguousarray(prim.indices, np.uint32).tobytes())
    return GpuPrimitive(vbo=vbo, ibo=ibo, index_count=len(prim.indices), vertex_count=prim.vertex_count,
                        material=prim.material, vaos={}, source=prim)


def upload_texture(ctx: moderngl.Context, image: np.ndarray, max_size: int | None = None,
                   internal_format: int | None = None) -> moderngl.Texture:
    """A mipmapped RGBA texture; ``max_size`` first shrinks big images (Pillow, Lanczos), which
    costs a one-frame render nothing visible and saves most of the mipmap building.
    ``internal_format``: e.g. GL_SRGB8_ALPHA8 for colour images the sampler decodes to linear."""
    if max_size and max(image.shape[:2]) > max_size:
        from PIL import Image

        img = Image.fromarray(np.ascontiguousarray(image))
        scale = max_size / max(img.size)
        img = img.resize((max(1, round(img.width * scale)), max(1, round(img.height * scale))), Image.LANCZOS)
        image = np.asarray(img)
    h, w = image.shape[:2]
    # GL's first row is the bottom, glTF UV (0,0) is the image's top-left: upload as is and
    # the v coordinate lands on the right row without flipping.
    tex = ctx.texture((w, h), 4, np.ascontiguousarray(image, np.uint8).tobytes(), internal_format=internal_format)
    tex.build_mipmaps()
    tex.filter = (moderngl.LINEAR_MIPMAP_NEAREST, moderngl.LINEAR)
    tex.repeat_x = tex.repeat_y = True
    return tex
