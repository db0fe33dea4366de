"""glTF materials: base colour factor and texture; each image decoded once, a broken one a warning."""

from __future__ import annotations

import numpy as np

from ..errors import ModelError
from ..model import Material
from .gltf_document import read_uri


def read_material(ctx, index: int, mat) -> Material:
    pbr = mat.pbrMetallicRoughness
    factor = (1.0, 1.0, 1.0, 1.0)
    texture = None
    if pbr is not None:
        if pbr.baseColorFactor is not None:
            factor = tuple(ctx.vector(pbr.baseColorFactor, 4, f"material {index} baseColorFactor"))
        if pbr.baseColorTexture is not None:
            texture = _texture_image(ctx, pbr.baseColorTexture.index, f"material {index}")
    return Material(name=mat.name or f"material{index}", base_color_factor=factor,
                    base_color_texture=texture, double_sided=bool(mat.doubleSided))


def _texture_image(ctx, tex_index, what: str) -> np.ndarray | None:
    """RGBA uint8 image of a texture; a broken image is a warning, not a failure."""
    textures = ctx.g.textures or []
    if not isinstance(tex_index, int) or not 0 <= tex_index < len(textures):
        ctx.fail(f"{what} uses texture {tex_index!r}, which does not exist")
    texture = textures[tex_index]
    basisu = texture.extensions.get("KHR_texture_basisu") if texture.extensions is not None else None
    src = basisu.source if basisu is not None else texture.source  # KTX2 first, its fallback else
    images = ctx.g.images or []
    if src is None:
        return None
    if not isinstance(src, int) or not 0 <= src < len(images):
        ctx.fail(f"texture {tex_index} uses image {src!r}, which does not exist")
    if src not in ctx.images:  # decoded once, however many textures and materials share it
        ctx.images[src] = _decode_image(ctx, src, images[src])
    return ctx.images[src]


def _decode_image(ctx, src: int, img) -> np.ndarray | None:
    from .images import decode_image

    try:
        if img.uri is not None:
            data = read_uri(ctx.path, img.uri, f"image {src}")
            if not img.uri.startswith("data:"):
                ctx.budget.add_input(len(data))
        elif img.bufferView is not None:
            data = ctx.buffer_view_bytes(img.bufferView, f"image {src}")
        else:
            raise ValueError("it has neither uri nor bufferView")
        return decode_image(data, ctx.budget, f"image {src}")
    except ModelError as e:  # a missing or refused image file: draw without it
        ctx.warnings.append(f"image {src} not loaded: {e.problem}; drawn untextured")
    except ValueError as e:
        ctx.warnings.append(f"image {src} could not be decoded ({e}); drawn untextured")
    return None
