"""DirectX .x materials: per-face material lists, colours, and textures found as DirectX tools find them."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ModelError
from ..model import Material
from .files import find_case_insensitive, read_file, resolve_inside
from .xfile_objects import XObject, XRef


def material_list(ctx, mesh: XObject, nf: int, what: str):
    """Per-face material slots (F,) and the model material index of each slot."""
    lists = mesh.objects("MeshMaterialList")
    if not lists:
        return np.zeros(nf, np.int64), [_default_material(ctx)]
    ml = lists[0]
    n = ml.nums
    if len(n) < 2:
        ctx.fail(f"{what}: MeshMaterialList holds {len(n)} numbers, not its two counts")
    nmat = ctx.count(n[0], f"{what} material count", 1 << 16)
    nidx = ctx.count(n[1], f"{what} material face count", len(n) - 2)
    slots = n[2:2 + nidx]
    if nidx == 1 or nidx < nf:  # one index for every face, or too few: repeat the last
        slots = np.concatenate([slots, np.full(max(nf - nidx, 0), slots[-1] if nidx else 0)])[:nf]
    slots = slots[:nf]
    mats = []
    for child in ml.children:
        if isinstance(child, XObject) and child.type == "Material":
            mats.append(_material(ctx, child))
        elif isinstance(child, XRef):
            ref = ctx.named.get(child.name)
            if ref is None or ref.type != "Material":
                ctx.warn_once(f"mat:{child.name}", f"material {child.name!r} is not defined; drawn grey")
                mats.append(_default_material(ctx))
            else:
                mats.append(_material(ctx, ref))
    while len(mats) < max(nmat, 1):
        mats.append(_default_material(ctx))
    return ctx.indices(slots, len(mats), f"{what}: face material"), mats


def roughness_from_power(power: float) -> float:
    """A Blinn-Phong exponent as a GGX roughness: alpha = sqrt(2 / (power + 2)) (Walter et al.'s
    match of the two lobes' widths), roughness = sqrt(alpha) (glTF squares it into alpha)."""
    return float((2.0 / (max(power, 0.0) + 2.0)) ** 0.25)


def _default_material(ctx) -> int:
    key = -1
    if key not in ctx.material_index:
        ctx.materials.append(Material(name="default", base_color_factor=(0.8, 0.8, 0.8, 1.0), metallic_factor=0.0,
                                      roughness_factor=0.7))
        ctx.material_index[key] = len(ctx.materials) - 1
    return ctx.material_index[key]


def _material(ctx, obj: XObject) -> int:
    key = id(obj)
    if key in ctx.material_index:
        return ctx.material_index[key]
    n = obj.nums
    color = tuple(float(v) for v in n[:4]) if len(n) >= 4 else (0.8, 0.8, 0.8, 1.0)
    power = float(n[4]) if len(n) >= 5 else 0.0
    emissive = tuple(float(v) for v in n[8:11]) if len(n) >= 11 else (0.0, 0.0, 0.0)
    texture = None
    for tf in obj.objects("TextureFilename")[:1]:
        if tf.strings:
            texture = _texture(ctx, tf.strings[0])
    ctx.materials.append(Material(name=obj.name or f"material{len(ctx.materials)}",
                                   base_color_factor=color, base_color_texture=texture,
                                   metallic_factor=0.0, roughness_factor=roughness_from_power(power),
                                   emissive_factor=emissive,
                                   alpha_mode="BLEND" if color[3] < 1.0 else "OPAQUE"))
    ctx.material_index[key] = len(ctx.materials) - 1
    return ctx.material_index[key]


def _texture(ctx, name: str):
    """The image a TextureFilename names, decoded once however many materials share it.

    Found as DirectX tools find it: the path as written (any case, per folder), else the bare
    file name next to the model (``tiny\\Tiny_skin.dds`` beside tiny_4anim.x). Not found or not
    decodable: a warning, and the material is drawn untextured.
    """
    from .images import decode_image

    try:
        written = resolve_inside(ctx.path, name, "texture")
        folder = Path(ctx.path).resolve().parent
        rel = written.relative_to(folder).as_posix()
        target = find_case_insensitive(folder, rel) or find_case_insensitive(folder, written.name)
        if target is None or not target.is_file():
            ctx.warn_once(f"tex:{name}", f"texture {name!r} not found next to the model or where it says; "
                                          "drawn untextured")
            return None
        if target not in ctx.textures:
            ctx.textures[target] = None
            data = read_file(target, ctx.path)
            ctx.budget.add_input(len(data))
            ctx.textures[target] = decode_image(data, ctx.budget, f"texture {name!r}")
        return ctx.textures[target]
    except ModelError as e:
        ctx.warn_once(f"tex:{name}", f"texture {name!r} not loaded: {e.problem}; drawn untextured")
    except ValueError as e:
        ctx.warn_once(f"tex:{name}", f"texture {name!r} could not be decoded ({e}); drawn untextured")
    return None
