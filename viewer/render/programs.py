"""Shader programs built from shaders/ with compile-time defines, cached per variant."""

from __future__ import annotations

import moderngl

from .. import resources


def _with_defines(source: str, defines: dict[str, object]) -> str:
    head, _, body = source.partition("\n")  # keep #version first
    lines = [f"#define {k} {'' if v is True else v}".rstrip() for k, v in defines.items()]
    return "\n".join([head, *lines, body])


class Programs:
    """The shader variants one renderer uses, compiled on first use and released with it: the
    variants are few (palette size, skinning, the material's switches), so the cache is bounded by
    what one model draws and lives as long as its renderer."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self._cache: dict[tuple, moderngl.Program] = {}

    def get(self, vert: str, frag: str | None, defines: dict | None = None,
            varyings: tuple[str, ...] = ()) -> moderngl.Program:
        defines = defines or {}
        key = (vert, frag, tuple(sorted(defines.items())), varyings)
        prog = self._cache.get(key)
        if prog is None:
            vs = _with_defines(resources.shader_source(vert), defines)
            fs = None if frag is None else _with_defines(resources.shader_source(frag), defines)
            prog = self.ctx.program(vertex_shader=vs, fragment_shader=fs,
                                    varyings=list(varyings) or ())
            self._cache[key] = prog
        return prog

    def mesh(self, palette_defines: dict, skinning: str, skinned: bool = True,
             capture: bool = False, extra: dict | None = None, frag: str = "lit.frag",
             frag_defines: dict | None = None) -> moderngl.Program:
        """The skinned (or, with ``skinned=False``, the static) mesh program; ``extra``: a primitive's
        vertex switches (INFLUENCES8, MORPH: GpuPrimitive.defines); ``frag`` / ``frag_defines``: the look."""
        defines = dict(palette_defines) | (extra or {}) | (frag_defines or {})
        defines["SKIN_DQS" if skinning == "dqs" else "SKIN_LBS"] = True
        if skinned:
            defines["SKINNED"] = True
        if capture:  # the skinning pass: world positions, normals (and tangents) into a buffer
            varyings = ("v_world", "v_normal") + (("v_tangent",) if defines.get("TANGENT") else ())
            return self.get("skinned.vert", None, defines, varyings=varyings)
        return self.get("skinned.vert", frag, defines)

    def passthrough(self, frag: str = "lit.frag", frag_defines: dict | None = None) -> moderngl.Program:
        """Draws the output of the skinning pass."""
        return self.get("skinned_passthrough.vert", frag, frag_defines)

    def lines(self) -> moderngl.Program:
        return self.get("lines.vert", "lines.frag")

    def release(self):
        for prog in self._cache.values():
            prog.release()
        self._cache.clear()
