"""Primitives and textures uploaded once; per frame only palettes and uniforms change."""

from __future__ import annotations

from dataclasses import dataclass, field

import moderngl
import numpy as np

from ..anim.mesh import Primitive

ATTRS = ("in_position", "in_normal", "in_uv", "in_color", "in_joints", "in_weights", "in_joints1", "in_weights1")
FORMATS = {"in_position": "3f", "in_normal": "3f", "in_uv": "2f", "in_color": "4f", "in_joints": "4i",
           "in_weights": "4f", "in_joints1": "4i", "in_weights1": "4f", "in_tangent": "4f"}
MORPH_ROW = 4096  # texels per row of the morph textures (any GL 3.3 allows 4096)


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
    skinned_vbo: moderngl.Buffer | None = None  # the skinning pass's output: (V, captured_floats) float32
    skinned_vaos: dict = field(default_factory=dict)  # program id -> VertexArray over skinned_vbo
    morph_deltas: moderngl.Texture | None = None  # every target's deltas (shaders/skinned.vert)

    @property
    def attributes(self) -> tuple[str, ...]:
        """The record's attributes: eight influences add JOINTS_1 / WEIGHTS_1, the file's tangents
        TANGENT (last)."""
        base = ATTRS if self.source.influences == 8 else ATTRS[:6]
        return base + ("in_tangent",) if self.source.tangents is not None else base

    @property
    def captured_floats(self) -> int:
        """Floats per vertex the skinning pass writes: position, normal (and the tangent)."""
        return 10 if self.source.tangents is not None else 6

    @property
    def defines(self) -> dict:
        """The vertex shader's switches this primitive needs (none in the common case)."""
        out = {}
        if self.source.influences == 8:
            out["INFLUENCES8"] = True
        if self.source.tangents is not None:
            out["TANGENT"] = True
        if self.morph_deltas is not None:
            out["MORPH"] = True
            out["MORPH_STRIDE"] = _morph_stride(self.source)
        return out

    def vao(self, ctx: moderngl.Context, program: moderngl.Program,
            indexed: bool = True) -> moderngl.VertexArray:
        """The vertex array for ``program``; ``indexed=False`` walks vertices in order (capture)."""
        key = (program.glo, indexed)
        vao = self.vaos.get(key)
        if vao is None:
            attrs = self.attributes
            names = [a for a in attrs if a in program]
            layout = " ".join(FORMATS[a] if a in names else _skip(FORMATS[a]) for a in attrs)
            vao = ctx.vertex_array(program, [(self.vbo, layout, *names)],
                                   index_buffer=self.ibo if indexed else None, index_element_size=4)
            self.vaos[key] = vao
        return vao

    def skinned_draw_vao(self, ctx: moderngl.Context, program: moderngl.Program) -> moderngl.VertexArray:
        """Draws the skinning pass's output with ``program``, uv and colour from the bind-pose buffer."""
        floats = self.captured_floats
        if self.skinned_vbo is None:
            self.skinned_vbo = ctx.buffer(reserve=self.vertex_count * 4 * floats, dynamic=True)
        vao = self.skinned_vaos.get(program.glo)
        if vao is None:
            captured = ("in_position", "in_normal", "in_tangent")[:2 + (floats > 6)]
            skinned = [a for a in captured if a in program]
            # the bind-pose record past position and normal (its own tangent is not the posed one)
            record = list(self.attributes[2:])
            rest = [a for a in record if a in program and a != "in_tangent"]
            layout = " ".join(["24x"] + [FORMATS[a] if a in rest else _skip(FORMATS[a]) for a in record])
            content = [(self.skinned_vbo, " ".join(FORMATS[a] if a in skinned else _skip(FORMATS[a])
                                                   for a in captured), *skinned)]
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
            skip = 4 * (self.captured_floats - 3)
            vao = ctx.vertex_array(program, [(self.skinned_vbo, f"3f {skip}x", "in_position")])
            self.skinned_vaos[key] = vao
        return vao

    def release(self):
        for v in self.vaos.values():
            v.release()
        for v in self.skinned_vaos.values():
            v.release()
        if self.skinned_vbo is not None:
            self.skinned_vbo.release()
        if self.morph_deltas is not None:
            self.morph_deltas.release()
        self.vbo.release()
        self.ibo.release()


def _skip(fmt: str) -> str:
    n = int(fmt[0])
    return f"{4 * n}x"


def interleave(prim: Primitive, positions=None, normals=None, tangents=None) -> np.ndarray:
    """One interleaved float32/int32 record per vertex (defaults where the file has none)."""
    v = prim.vertex_count
    fields = [("p", "<f4", 3), ("n", "<f4", 3), ("uv", "<f4", 2), ("c", "<f4", 4), ("j", "<i4", 4),
              ("w", "<f4", 4)]
    if prim.influences == 8:
        fields += [("j1", "<i4", 4), ("w1", "<f4", 4)]
    if prim.tangents is not None:
        fields += [("t", "<f4", 4)]
    rec = np.zeros(v, dtype=fields)
    if prim.tangents is not None:
        rec["t"] = prim.tangents if tangents is None else tangents
    rec["p"] = prim.positions if positions is None else positions
    rec["n"] = prim.normals if normals is None else normals
    if prim.texcoords is not None:
        rec["uv"] = prim.texcoords
    rec["c"] = 1.0 if prim.colors is None else prim.colors
    if prim.joints is not None:
        rec["j"] = prim.joints[:, :4]
        rec["w"] = prim.weights[:, :4]
        if prim.influences == 8:
            rec["j1"] = prim.joints[:, 4:]
            rec["w1"] = prim.weights[:, 4:]
    else:
        rec["w"] = (1.0, 0.0, 0.0, 0.0)
    return rec


def upload_primitive(ctx: moderngl.Context, prim: Primitive, dynamic: bool = False) -> GpuPrimitive:
    vbo = ctx.buffer(interleave(prim).tobytes(), dynamic=dynamic)
    ibo = ctx.buffer(np.ascontiguousarray(prim.indices, np.uint32).tobytes())
    return GpuPrimitive(vbo=vbo, ibo=ibo, index_count=len(prim.indices), vertex_count=prim.vertex_count,
                        material=prim.material, vaos={}, source=prim, morph_deltas=_morph_texture(ctx, prim))


def row_texture(ctx: moderngl.Context, texels: np.ndarray, components: int) -> moderngl.Texture:
    """(n, components) float32 texels in rows of MORPH_ROW (the shader's row_fetch), nearest, no mips."""
    n = len(texels)
    width = min(max(n, 1), MORPH_ROW)
    rows = max(-(-n // width), 1)
    data = np.zeros((rows * width, components), np.float32)
    data[:n] = texels
    tex = ctx.texture((width, rows), components, data.tobytes(), dtype="f4")
    tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
    return tex


def _morph_stride(prim: Primitive) -> int:
    """Texels per target and vertex: the position delta, the normal's, the tangent's (used only
    where the primitive has tangents of its own)."""
    t = prim.targets
    if prim.tangents is not None and t.tangents is not None:
        return 3
    return 2 if t.normals is not None else 1


def _morph_texture(ctx: moderngl.Context, prim: Primitive) -> moderngl.Texture | None:
    """The deltas as texels (t * V + v) * stride + k: position (k = 0), normal (1), tangent (2)."""
    targets = prim.targets
    if targets is None or targets.count == 0:
        return None
    stride = _morph_stride(prim)
    zeros = np.zeros_like(targets.positions)
    parts = [targets.positions, targets.normals if targets.normals is not None else zeros, targets.tangents]
    deltas = np.stack(parts[:stride], axis=2).reshape(-1, 3)  # (T, V, stride, 3) flattened
    texels = np.concatenate([deltas, np.zeros((len(deltas), 1), np.float32)], axis=1)
    return row_texture(ctx, texels, 4)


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
