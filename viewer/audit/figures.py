"""What an asset costs: vertices, triangles, draw calls, joints, clips, keys and bytes; and its
material checks (texture sizes, required extensions)."""

from __future__ import annotations

from .facts import skin_joints
from .records import Finding

MAX_TEXTURE = 4096


def figures(model) -> dict:
    drawn = [m for m in model.meshes if m.in_scene]
    prims = [p for m in drawn for p in m.primitives]
    geometry = sum(_bytes(p.positions, p.normals, p.indices, p.texcoords, p.colors, p.joints, p.weights,
                          p.tangents, *_morph_arrays(p)) for p in prims)
    textures = {id(t): t for t in _textures(model)}
    animation = sum(_bytes(t.times, t.values) for c in model.clips for t in (*c.tracks, *c.morph_tracks))
    return {
        "vertices": int(sum(p.vertex_count for p in prims)),
        "triangles": int(sum(len(p.indices) // 3 for p in prims)),
        "draw_calls": len(prims),
        "meshes": len(drawn),
        # joints a skin binds (shared between skins counted once); a bare skeleton's nodes (BVH)
        "joints": len(skin_joints(model)) if model.skins else (model.skeleton.joint_count if not drawn else 0),
        "nodes": int(model.skeleton.joint_count),
        "skins": len(model.skins),
        "morph_targets": int(sum(m.target_count for m in drawn)),
        "materials": len(model.materials),
        "textures": len(textures),
        "clips": len(model.clips),
        "keys": int(sum(len(t.times) for c in model.clips for t in (*c.tracks, *c.morph_tracks))),
        "bytes": {"geometry": int(geometry), "textures": int(sum(t.nbytes for t in textures.values())),
                  "animation": int(animation)},
    }


def _bytes(*arrays) -> int:
    return sum(a.nbytes for a in arrays if a is not None)


def _morph_arrays(prim):
    t = prim.targets
    return () if t is None else (t.positions, t.normals, t.tangents)


def _textures(model):
    for m in model.materials:
        for name in ("base_color_texture", "metallic_roughness_texture", "normal_texture", "occlusion_texture",
                     "emissive_texture"):
            image = getattr(m, name)
            if image is not None:
                yield image


def check_materials(model) -> list[Finding]:
    out = []
    for i, m in enumerate(model.materials):
        for name in ("base_color_texture", "metallic_roughness_texture", "normal_texture", "occlusion_texture",
                     "emissive_texture"):
            image = getattr(m, name)
            if image is not None and max(image.shape[:2]) > MAX_TEXTURE:
                out.append(Finding.of("material.texture-size", f"material {m.name or i!r} {name.replace('_', ' ')} "
                                      f"is {image.shape[1]}x{image.shape[0]}", material=m.name or str(i)))
    ext = model.source.get("extensions") or {}
    missing = sorted(set(ext.get("required", [])) - set(ext.get("supported", [])))
    if missing:  # the glTF reader refuses these; another reader's record of them still counts
        out.append(Finding.of("material.extension", f"requires {', '.join(missing)}"))
    return out

