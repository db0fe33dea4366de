"""Line overlays: the ground grid and the skeleton's bones."""

from __future__ import annotations

import moderngl
import numpy as np


def nice_step(x: float) -> float:
    """The 1-2-5 series value at or above x (metres: 0.1, 0.2, 0.5, 1, ...)."""
    base = 10 ** np.floor(np.log10(max(x, 1e-9)))
    for m in (1, 2, 5, 10):
        if m * base >= x:
            return float(m * base)
    return float(10 * base)


def grid_lines(center: np.ndarray, size: float, height: float) -> np.ndarray:
    """Line vertices (x, y, z, r, g, b, a) of a square grid on the plane y = height."""
    step = nice_step(size / 8)
    half = np.ceil(size / step) * step
    cx = np.round(center[0] / step) * step
    cz = np.round(center[2] / step) * step
    ticks = np.arange(-half, half + step / 2, step)
    n = len(ticks)
    verts = np.zeros((n * 4, 7), np.float32)
    major = np.isclose(np.mod(np.round((cx + ticks) / step), 5), 0)
    color = np.where(major[:, None], [0.55, 0.57, 0.62, 0.9], [0.4, 0.42, 0.46, 0.6])
    for axis in range(2):  # lines along x, then along z
        block = verts[axis * 2 * n:(axis + 1) * 2 * n].reshape(n, 2, 7)
        if axis == 0:
            block[:, :, 0] = cx + np.array([-half, half])
            block[:, :, 2] = (cz + ticks)[:, None]
        else:
            block[:, :, 0] = (cx + ticks)[:, None]
            block[:, :, 2] = cz + np.array([-half, half])
        block[:, :, 1] = height
        block[:, :, 3:] = color[:, None, :]
    return verts


class LineBatch:
    """A dynamic vertex buffer of coloured lines drawn with the lines program."""

    def __init__(self, ctx: moderngl.Context, program: moderngl.Program, capacity: int):
        self.ctx, self.program = ctx, program
        self.capacity = max(capacity, 2)
        self.vbo = ctx.buffer(reserve=self.capacity * 28, dynamic=True)
        self.vao = ctx.vertex_array(program, [(self.vbo, "3f 4f", "in_position", "in_color")])
        self.count = 0

    def set(self, verts: np.ndarray):
        verts = np.ascontiguousarray(verts, np.float32)
        if len(verts) > self.capacity:
            self.vbo.orphan(len(verts) * 28)
            self.capacity = len(verts)
        self.vbo.write(verts)
        self.count = len(verts)

    def draw(self, view_proj: np.ndarray, fade_center=None, fade_radius: float = 0.0):
        self.program["u_view_proj"].write(np.ascontiguousarray(view_proj.T, np.float32))
        self.program["u_fade_radius"].value = float(fade_radius)
        if fade_center is not None:
            self.program["u_fade_center"].value = tuple(map(float, fade_center))
        self.vao.render(moderngl.LINES, vertices=self.count)

    def release(self):
        self.vao.release()
        self.vbo.release()


def bone_pairs(parents: np.ndarray, joints: np.ndarray) -> np.ndarray:
    """(B, 2) pairs of skeleton indices (joint, nearest ancestor among ``joints``)."""
    member = {int(j) for j in joints}
    pairs = []
    for j in joints:  # load time only
        p = parents[j]
        while p >= 0 and int(p) not in member:
            p = parents[p]
        if p >= 0:
            pairs.append((int(j), int(p)))
    return np.asarray(pairs, np.int64).reshape(-1, 2)


def bone_lines(world: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """Line vertices for bones: child end light, parent end saturated."""
    verts = np.zeros((len(pairs) * 2, 7), np.float32)
    verts[0::2, :3] = world[pairs[:, 0], :3, 3]
    verts[1::2, :3] = world[pairs[:, 1], :3, 3]
    verts[0::2, 3:] = (1.0, 0.85, 0.3, 1.0)
    verts[1::2, 3:] = (1.0, 0.45, 0.1, 1.0)
    return verts
