"""FBX materials: base colour (factor and opacity, from ufbx's PBR view) and its texture, embedded
in the file or found beside it; a texture that cannot be loaded is a warning, drawn untextured."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ModelError
from ..model import Material
from .files import read_file, resolve_inside
from .images import decode_image


def read_materials(ctx) -> list[Material]:
    images = [_texture(ctx, i, t) for i, t in enumerate(ctx.meta.get("textures", []))]
    out = []
    for i, m in enumerate(ctx.meta.get("materials", [])):
        color = np.clip(np.nan_to_num(np.asarray(m["color"], np.float64)[:4]), 0.0, 1.0)
        tex = m.get("texture")
        out.append(Material(name=m.get("name") or f"material{i}", base_color_factor=tuple(map(float, color)),
                            base_color_texture=images[tex] if tex is not None and tex < len(images) else None))
    return out


def _texture(ctx, index: int, tex: dict):
    label = tex.get("name") or f"texture {index}"
    try:
        if tex.get("content"):
            if tex["content"] not in ctx.arrays:
                ctx.fail(f"the FBX parser returned no {tex['content']}")
            data = ctx.arrays[tex["content"]].tobytes()
        else:
            data = read_file(_find_texture(ctx.path, tex), ctx.path)
        return decode_image(data)
    except ModelError as e:
        ctx.warnings.append(f"texture {label!r} not loaded: {e.problem}; drawn untextured")
    except ValueError as e:
        ctx.warnings.append(f"texture {label!r} could not be decoded ({e}); drawn untextured")
    return None


def _find_texture(model: Path, tex: dict) -> Path:
    """The relative path inside the model's folder, else a file of the same name beside the model."""
    rel = tex.get("relative", "").replace("\\", "/")
    try:
        target = resolve_inside(model, rel, "texture")
        if target.is_file():
            return target
    except ModelError:
        pass
    base = rel.rsplit("/", 1)[-1] or tex.get("absolute", "").replace("\\", "/").rsplit("/", 1)[-1]
    if base:
        for p in model.resolve().parent.iterdir():
            if p.name.lower() == base.lower() and p.is_file():
                return p
    raise ModelError(model, f"{base or rel!r} is not in the model's folder")
