"""glTF materials: the metallic-roughness model with its textures; each image decoded once, a broken one a
warning."""

from __future__ import annotations

import math

import numpy as np

from ..errors import ModelError
from ..model import Material
from .gltf_document import read_uri

ALPHA_MODES = ("OPAQUE", "MASK", "BLEND")


def read_material(ctx, index: int, mat) -> Material:
    what = f"material {index}"
    pbr = mat.pbrMetallicRoughness
    fields: dict = {}
    if pbr is not None:
        if pbr.baseColorFactor is not None:
            factor = ctx.vector(pbr.baseColorFactor, 4, f"{what} baseColorFactor")
            fields["base_color_factor"] = tuple(map(float, factor))
        fields["metallic_factor"] = _number(ctx, pbr.metallicFactor, 1.0, f"{what} metallicFactor", 0.0, 1.0)
        fields["roughness_factor"] = _number(ctx, pbr.roughnessFactor, 1.0, f"{what} roughnessFactor", 0.0, 1.0)
        fields["base_color_texture"] = _info_image(ctx, pbr.baseColorTexture, what)
        fields["metallic_roughness_texture"] = _info_image(ctx, pbr.metallicRoughnessTexture, what)
    normal, occlusion = mat.normalTexture, mat.occlusionTexture
    fields["normal_texture"] = _info_image(ctx, normal, what)
    fields["normal_scale"] = _number(ctx, _field(normal, "scale"), 1.0, f"{what} normalTexture.scale")
    fields["occlusion_texture"] = _info_image(ctx, occlusion, what)
    fields["occlusion_strength"] = _number(ctx, _field(occlusion, "strength"), 1.0,
                                           f"{what} occlusionTexture.strength", 0.0, 1.0)
    if mat.emissiveFactor is not None:
        fields["emissive_factor"] = tuple(map(float, ctx.vector(mat.emissiveFactor, 3, f"{what} emissiveFactor")))
    fields["emissive_texture"] = _info_image(ctx, mat.emissiveTexture, what)
    strength = _field(mat.extensions, "KHR_materials_emissive_strength")
    fields["emissive_strength"] = _number(ctx, _field(strength, "emissiveStrength"), 1.0,
                                          f"{what} emissiveStrength", 0.0, 1e6)
    fields.update(_alpha(ctx, mat, what))
    unlit = mat.extensions is not None and "KHR_materials_unlit" in mat.extensions
    return Material(name=mat.name or f"material{index}", double_sided=bool(mat.doubleSided), unlit=unlit,
                    **fields)


def _alpha(ctx, mat, what: str) -> dict:
    mode = mat.alphaMode if mat.alphaMode is not None else "OPAQUE"
    if mode not in ALPHA_MODES:
        ctx.warn_once(f"alpha:{mode!r}", f"{what} alphaMode {mode!r} is not OPAQUE, MASK or BLEND; drawn opaque")
        mode = "OPAQUE"
    return {"alpha_mode": mode, "alpha_cutoff": _number(ctx, mat.alphaCutoff, 0.5, f"{what} alphaCutoff", 0.0)}


def _field(obj, name: str):
    """A member of a JSON object (a textureInfo, an extension); None when absent or not an object."""
    if obj is None or isinstance(obj, str | int | float | list):
        return None
    return obj.get(name) if isinstance(obj, dict) else getattr(obj, name, None)


def _number(ctx, value, default: float, what: str, lo: float = -math.inf, hi: float = math.inf) -> float:
    if value is None:
        return default
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        ctx.fail(f"{what} is {value!r}, expected a number")
    if not lo <= value <= hi:
        ctx.warn_once(f"range:{what}", f"{what} {value} is outside [{lo:g}, {hi:g}]; clamped")
    return float(min(max(value, lo), hi))


def _info_image(ctx, info, what: str) -> np.ndarray | None:
    if info is None:
        return None
    tex_index = _field(info, "index")
    if _field(info, "texCoord") not in (None, 0):
        ctx.warn_once(f"texcoord:{what}", f"{what} samples a texture with TEXCOORD_{_field(info, 'texCoord')}; "
                                          "drawn with TEXCOORD_0")
    return _texture_image(ctx, tex_index, what)


def _texture_image(ctx, tex_index, what: str) -> np.ndarray | None:
    """RGBA uint8 image of a texture; a broken image is a warning, not a failure."""
    textures = ctx.g.textures or []
    if isinstance(tex_index, bool) or not isinstance(tex_index, int) or not 0 <= tex_index < len(textures):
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
