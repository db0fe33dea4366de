"""Bone palette storage on the GPU, sized from the GL limits.

A uniform block while the palette fits GL_MAX_UNIFORM_BLOCK_SIZE, a float
texture read with texelFetch beyond it: no fixed small MAX_BONES. One upload
per skin per frame, straight from the (K, rows, 4) float32 array.
"""

from __future__ import annotations

import moderngl
import numpy as np

ROWS = {"lbs": 4, "dqs": 3}  # vec4s per joint: matrix columns / real, dual, scale


def max_ubo_vec4s(ctx: moderngl.Context) -> int:
    return int(ctx.info["GL_MAX_UNIFORM_BLOCK_SIZE"]) // 16


def choose_storage(ctx: moderngl.Context, joints: int, request: str = "auto") -> str:
    if request in ("ubo", "texture"):
        if request == "ubo" and joints * ROWS["lbs"] > max_ubo_vec4s(ctx):
            raise ValueError(f"{joints} joints do not fit a uniform block on this GL")
        return request
    return "ubo" if joints * ROWS["lbs"] <= max_ubo_vec4s(ctx) else "texture"


def ubo_capacity(joints: int) -> int:
    """Joint capacity of a UBO variant: rounded up so few shader variants are compiled."""
    cap = 16
    while cap < joints:
        cap *= 2
    return cap


class PaletteStore:
    """The palette of one skin, in a UBO or an RGBA32F texture."""

    def __init__(self, ctx: moderngl.Context, joints: int, storage: str, capacity: int):
        self.ctx, self.joints, self.storage, self.capacity = ctx, joints, storage, capacity
        if storage == "ubo":
            self.ubo = ctx.buffer(reserve=capacity * ROWS["lbs"] * 16, dynamic=True)
            self.tex = None
        else:
            self.ubo = None
            self.tex = ctx.texture((ROWS["lbs"], joints), 4, dtype="f4")
            self.tex.filter = (moderngl.NEAREST, moderngl.NEAREST)

    def defines(self, skinning: str) -> dict:
        if self.storage == "ubo":
            return {"PALETTE_UBO": self.capacity * ROWS[skinning]}
        return {"PALETTE_TEXTURE": True}

    def upload(self, rows: np.ndarray):
        """rows: (K, R, 4) float32, R = 4 matrix columns (LBS) or 3 dual-quaternion rows (DQS)."""
        data = np.ascontiguousarray(rows, dtype=np.float32)
        if self.ubo is not None:
            self.ubo.write(data)
        else:
            r = data.shape[1]
            self.tex.write(data, viewport=(0, 0, r, self.joints))

    def bind(self, program: moderngl.Program, unit: int):
        if self.ubo is not None:
            program["Palette"].binding = unit
            self.ubo.bind_to_uniform_block(unit)
        else:
            program["palette_tex"].value = unit
            self.tex.use(unit)

    def release(self):
        for obj in (self.ubo, self.tex):
            if obj is not None:
                obj.release()


def lbs_rows(palette: np.ndarray) -> np.ndarray:
    """(K, 4, 4) column-vector matrices -> (K, 4 columns, 4) for the shader's mat4(c0..c3)."""
    return np.swapaxes(palette, -1, -2)
