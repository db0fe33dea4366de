"""A Model (skeleton, skins, meshes, materials) and one baked clip as a .glb, through io/gltf_writer.

Node i is skeleton joint i (so skins and channels index joints directly); each joint gets a LINEAR,
float32 translation / rotation / scale channel wherever it moves off its rest value, which three.js
and Blender both read (the Khronos glTF validator reports no errors).
"""

from __future__ import annotations

import io

import numpy as np


def write_model(model, path, clip_name: str, times, translation, rotation, scale, weights=None) -> None:
    """``weights``: (F, S) baked morph weights in the skeleton's morph slots (None: no weights channels)."""
    from ..io.gltf_writer import GltfWriter

    w = GltfWriter()
    skel = model.skeleton
    children: list[list[int]] = [[] for _ in skel.names]
    for j, p in enumerate(skel.parents):
        if p >= 0:
            children[p].append(j)
    for j, name in enumerate(skel.names):
        w.node(name, translation=skel.rest_translation[j].tolist(), rotation=skel.rest_rotation[j].tolist(),
               scale=skel.rest_scale[j].tolist(), children=children[j] or None)
    materials = [_material(w, m) for m in model.materials]
    for skin in model.skins:
        w.skin([int(j) for j in skin.joints], skin.inverse_bind, name=skin.name or None)
    for mesh in model.meshes:
        if not mesh.in_scene:
            continue
        prims = [_primitive(w, p, materials) for p in mesh.primitives]
        rest = [float(v) for v in skel.morph.rest[skel.morph.slots(mesh.node)]] if mesh.target_count else None
        w.doc.nodes[mesh.node].mesh = w.mesh(prims, name=mesh.name or None, weights=rest,
                                             target_names=list(mesh.target_names) or None)
        if mesh.skin is not None:
            w.doc.nodes[mesh.node].skin = mesh.skin
    roots = [int(j) for j in np.flatnonzero(skel.parents < 0)]
    if any(not _common_root(skel, s.joints) for s in model.skins):  # glTF wants one: a node over them all
        roots = [w.node("export_root", children=roots)]
    w.scene(roots)
    if len(times) > 1:
        channels = _channels(model, times, translation, rotation, scale) + _weight_channels(model, times, weights)
        w.animation(clip_name, channels)
    w.save_glb(path)


def _common_root(skel, joints) -> bool:
    """Whether the joints share an ancestor (glTF's SKIN_NO_COMMON_ROOT rule)."""
    roots = set()
    for j in joints:
        j = int(j)
        while skel.parents[j] >= 0:
            j = int(skel.parents[j])
        roots.add(j)
    return len(roots) <= 1


def _channels(model, times, translation, rotation, scale) -> list:
    """A channel per joint and path, except where it would change nothing: a path that holds the rest
    value all through (within 1e-7), and the nodes of skinned meshes (glTF ignores their transform)."""
    skel = model.skeleton
    skinned_nodes = {m.node for m in model.meshes if m.skin is not None}
    skin_joints = {int(j) for s in model.skins for j in s.joints}
    rest = {"translation": skel.rest_translation, "rotation": skel.rest_rotation, "scale": skel.rest_scale}
    out = []
    for j in range(skel.joint_count):
        if j in skinned_nodes and j not in skin_joints:
            continue
        for path, values in (("translation", translation), ("rotation", rotation), ("scale", scale)):
            keys = values[:, j]
            still = np.abs(keys - rest[path][j]).max() <= 1e-7
            if path == "rotation":  # q and -q are the same rotation
                still = still or np.abs(keys + rest[path][j]).max() <= 1e-7
            if not still:
                out.append((j, path, times, keys, "LINEAR"))
    return out


def _weight_channels(model, times, weights) -> list:
    """A "weights" channel per morphed node whose weights move (glTF: K x W scalars, key-major). The
    nodes come from the skeleton's morph slots, so an animation-only file (meshes left out, merged
    later onto the model's) keeps them too."""
    if weights is None:
        return []
    morph = model.skeleton.morph
    out = []
    for node in np.unique(morph.slot_joint):
        slots = morph.slots(int(node))
        keys = np.asarray(weights[:, slots], np.float32)
        if np.abs(keys - morph.rest[slots]).max() > 1e-7:
            out.append((int(node), "weights", times, keys.reshape(-1, 1), "LINEAR"))
    return out


def _material(w, m) -> int:
    png = None
    if m.base_color_texture is not None:
        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(np.asarray(m.base_color_texture, np.uint8)).save(buf, format="PNG")
        png = buf.getvalue()
    return w.material(m.name or "material", m.base_color_factor, png)


def _primitive(w, p, materials) -> dict:
    attrs = {"POSITION": w.accessor(np.asarray(p.positions, np.float32), min_max=True),
             "NORMAL": w.accessor(np.asarray(p.normals, np.float32))}
    if p.texcoords is not None:
        attrs["TEXCOORD_0"] = w.accessor(np.asarray(p.texcoords, np.float32))
    if p.colors is not None:
        attrs["COLOR_0"] = w.accessor(np.asarray(p.colors, np.float32))
    if p.joints is not None:  # four influences a set: eight go as JOINTS_0 / JOINTS_1
        for k in range(0, p.joints.shape[1], 4):
            attrs[f"JOINTS_{k // 4}"] = w.accessor(np.ascontiguousarray(p.joints[:, k:k + 4], np.uint16))
            attrs[f"WEIGHTS_{k // 4}"] = w.accessor(np.ascontiguousarray(p.weights[:, k:k + 4], np.float32))
    out = {"attributes": attrs, "indices": w.accessor(np.asarray(p.indices, np.uint32))}
    if p.targets is not None:
        t = p.targets
        out["targets"] = [{"POSITION": w.accessor(np.asarray(t.positions[i], np.float32), min_max=True),
                           **({"NORMAL": w.accessor(np.asarray(t.normals[i], np.float32))}
                              if t.normals is not None else {})} for i in range(t.count)]
    if p.material is not None and p.material < len(materials):
        out["material"] = materials[p.material]
    return out
