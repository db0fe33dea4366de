"""DirectX .x (text, binary, MSZIP-compressed) into the runtime model, one module per concept:
xfile_tokens (bytes to tokens), xfile_objects (tokens to a tree), then xfile_frames, xfile_meshes,
xfile_materials, xfile_skins and xfile_animations over one XContext.

Coordinates: .x is left-handed with row vectors (p' = p M). The viewer is
right-handed with column vectors, Y up. The conversion is a mirror of Z,
S = diag(1, 1, -1), done in these modules and nowhere else:
  matrices   M' = S M^T S     (transpose: row -> column vectors; S: handedness)
  points     (x, y, z) -> (x, y, -z); normals likewise
  triangles  winding reversed (a mirror turns front faces into back faces)
  rotation keys (w, x, y, z) -> (x, y, -z, w): .x stores the conjugate of the
             frame's rotation (D3DX convention); conjugating and mirroring Z
             leave only z negated
  position keys z negated; scale keys unchanged.
Key times are ticks: AnimTicksPerSecond, or 4800 when absent as D3DX assumes.
"""

from __future__ import annotations

from pathlib import Path

from ..model import Model
from .budget import Budget
from .files import read_file
from .xfile_animations import read_clip
from .xfile_context import XContext
from .xfile_frames import build_skeleton, read_frames, to_viewer_matrix
from .xfile_meshes import read_mesh
from .xfile_objects import parse_objects
from .xfile_tokens import tokenize

__all__ = ["load_xfile", "to_viewer_matrix"]
TOP_LEVEL = ("Frame", "Mesh", "Material", "AnimTicksPerSecond", "AnimationSet", "Header")


def load_xfile(path: str | Path) -> Model:
    path = Path(path)
    data = read_file(path, path)
    budget = Budget(path)
    budget.add_input(len(data))
    items, info = tokenize(path, data)
    ctx = XContext(path, parse_objects(path, items), info, budget)
    for r in ctx.roots:
        if r.type == "AnimTicksPerSecond":
            if len(r.nums) < 1 or r.nums[0] <= 0:
                ctx.fail("AnimTicksPerSecond must be a positive number")
            ctx.ticks = float(r.nums[0])
        elif r.type not in TOP_LEVEL:
            ctx.warn_once(f"top:{r.type}", f"skipped unknown data object {r.type!r}")
    read_frames(ctx)
    skeleton = build_skeleton(ctx)
    meshes, skins = [], []
    for node, mesh in ctx.mesh_objects:
        m = read_mesh(ctx, node, mesh, skins)
        if m is not None:
            meshes.append(m)
    clips = [read_clip(ctx, k, s) for k, s in enumerate(r for r in ctx.roots if r.type == "AnimationSet")]
    source = {"x_version": info["version"], "x_encoding": info["format"], "float_bits": info["float_bits"],
              "ticks_per_second": ctx.ticks, "node_count": skeleton.joint_count, "scenes": [],
              "default_scene": None, **ctx.stats.as_dict()}
    ctx.warnings.extend(ctx.stats.warnings())
    return Model(path=path, format="x", skeleton=skeleton, skins=skins, meshes=meshes, materials=ctx.materials,
                 clips=[c for c in clips if c is not None], warnings=ctx.warnings, source=source)
