"""glTF meshes: primitives triangulated, attributes checked, influences kept to four or eight,
morph targets read (gltf_morph).

A skinned mesh ignores its node's transform (the spec); a mesh drawn by many nodes is decoded once.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..anim.mesh import Primitive, Skin, SkinnedMesh
from . import geometry, gltf_morph
from .gltf_draco import decode_primitive, draco_extension
from .reader_common import f32, read_only

MODES = {0: "POINTS", 1: "LINES", 2: "LINE_LOOP", 3: "LINE_STRIP", 4: "TRIANGLES",
         5: "TRIANGLE_STRIP", 6: "TRIANGLE_FAN"}


def read_meshes(ctx, skins: list[Skin], in_scene: np.ndarray, material_count: int):
    """The meshes, and each morphed node's default weights by skeleton joint (for the MorphLayout)."""
    out, rest_weights = [], {}
    meshes = ctx.g.meshes or []
    for i, node in enumerate(ctx.nodes):
        if node.mesh is None:
            continue
        if not isinstance(node.mesh, int) or not 0 <= node.mesh < len(meshes):
            ctx.fail(f"node {i} uses mesh {node.mesh!r}, which does not exist")
        skin_index = node.skin
        if skin_index is not None and (not isinstance(skin_index, int)
                                       or not 0 <= skin_index < len(skins)):
            ctx.fail(f"node {i} uses skin {skin_index!r}, which does not exist")
        mesh = meshes[node.mesh]
        joint_count = len(skins[skin_index].joints) if skin_index is not None else 0
        prims = _primitives(ctx, node.mesh, mesh, joint_count, material_count)
        if any(p.skinned for p in prims) and skin_index is None:
            ctx.warn_once(f"rigid:{node.mesh}", f"mesh {node.mesh} is skinned but drawn by node {i} without a "
                                                 "skin; drawn rigidly")
            prims = _primitives(ctx, node.mesh, mesh, joint_count, material_count, rigid=True)
        if skin_index is not None and not any(p.skinned for p in prims):
            ctx.warnings.append(f"node {i} has a skin but its mesh has no JOINTS_0/WEIGHTS_0; "
                                 "drawn rigidly")
            skin_index = None
        count = gltf_morph.target_count(ctx, node.mesh, prims)
        names = gltf_morph.target_names(ctx, node.mesh, mesh, count) if count else ()
        if count:
            rest_weights[int(ctx.joint_of[i])] = gltf_morph.default_weights(ctx, i, node, node.mesh, mesh, count)
        out.append(SkinnedMesh(name=mesh.name or f"mesh{node.mesh}", node=int(ctx.joint_of[i]),
                               primitives=tuple(prims), skin=skin_index,
                               in_scene=bool(in_scene[i]), source_node=i, target_names=names))
    return out, rest_weights


def _primitives(ctx, mesh_index: int, mesh, joint_count: int, material_count: int,
                rigid: bool = False) -> list[Primitive]:
    """The mesh's primitives, decoded once per (mesh, skin size) however many nodes draw it."""
    key = (mesh_index, joint_count, rigid)
    if key not in ctx.mesh_primitives:
        if rigid:
            prims = [dataclasses.replace(p, joints=None, weights=None)
                     for p in _primitives(ctx, mesh_index, mesh, joint_count, material_count)]
        else:
            prims = []
            for pi, prim in enumerate(mesh.primitives or []):
                p = _primitive(ctx, prim, f"mesh {mesh_index} primitive {pi}", joint_count, material_count)
                if p is not None:
                    prims.append(p)
        ctx.mesh_primitives[key] = prims
    return ctx.mesh_primitives[key]


def _attribute(attrs, name: str):
    return getattr(attrs, name, None)


def _primitive(ctx, prim, what: str, joint_count: int, material_count: int) -> Primitive | None:
    mode = prim.mode if prim.mode is not None else 4
    if mode not in (4, 5, 6):
        ctx.warnings.append(f"{what} uses mode {MODES.get(mode, mode)}; only triangles are "
                             "drawn, skipped")
        return None
    attrs = prim.attributes
    if attrs is None:
        ctx.fail(f"{what} has no attributes")
    if draco_extension(prim) is not None:
        decode_primitive(ctx, prim, what)
    pos_index = _attribute(attrs, "POSITION")
    if pos_index is None:
        ctx.fail(f"{what} has no POSITION attribute")
    positions = _float_attr(ctx, pos_index, 3, f"{what} POSITION")
    v = len(positions)
    if prim.indices is not None:
        raw = ctx.acc.read(prim.indices, as_float=False, what=f"{what} indices")
        if raw.shape[1] != 1 or raw.dtype.kind not in "ui":
            ctx.fail(f"{what} indices accessor is not SCALAR unsigned integers")
        indices = raw[:, 0].astype(np.int64)
        if len(indices) and indices.max() >= v:
            ctx.fail(f"{what} index {int(indices.max())} is out of range ({v} vertices)")
    else:
        indices = np.arange(v, dtype=np.int64)
    indices = geometry.triangle_list(indices, mode)
    if len(indices) % 3:
        ctx.fail(f"{what} has {len(indices)} indices, not a multiple of 3")
    normal_index = _attribute(attrs, "NORMAL")
    if normal_index is not None:
        normals = geometry.unit(_float_attr(ctx, normal_index, 3, f"{what} NORMAL", v))
    else:
        normals = geometry.smooth_normals(positions, indices)
    # glTF: without normals, the file's tangents MUST be ignored (the normals are made here)
    tangents = _tangents(ctx, attrs, what, v) if normal_index is not None else None
    texcoords = _base_color_texcoords(ctx, attrs, prim.material, what, v)
    colors = None
    if _attribute(attrs, "COLOR_0") is not None:
        c = _float_attr(ctx, attrs.COLOR_0, None, f"{what} COLOR_0", v)
        if c.shape[1] not in (3, 4):
            ctx.fail(f"{what} COLOR_0 must be VEC3 or VEC4")
        colors = c if c.shape[1] == 4 else np.concatenate([c, np.ones((v, 1), c.dtype)], 1)
    joints, weights = _influences(ctx, attrs, what, v, joint_count)
    material = prim.material
    if material is not None and (not isinstance(material, int) or not 0 <= material < material_count):
        ctx.fail(f"{what} uses material {material!r}, which does not exist")
    return Primitive(
        positions=f32(positions), normals=f32(normals), indices=read_only(indices.astype(np.uint32)),
        texcoords=None if texcoords is None else f32(texcoords),
        colors=None if colors is None else f32(colors),
        joints=None if joints is None else read_only(joints.astype(np.uint16)),
        weights=None if weights is None else f32(weights), material=material,
        targets=gltf_morph.read_targets(ctx, prim, what, v),
        tangents=None if tangents is None else f32(tangents),
    )


def _tangents(ctx, attrs, what, v) -> np.ndarray | None:
    """TANGENT (VEC4: xyz and the bitangent's sign w) with unit xyz and w exactly +-1, or None."""
    index = _attribute(attrs, "TANGENT")
    if index is None:
        return None
    t = ctx.acc.read(index, as_float=True, what=f"{what} TANGENT")
    if t.shape != (v, 4):  # not what glTF allows: drawn without it (screen-space frames), as before
        ctx.warn_once(f"tangent {index}", f"{what} TANGENT has shape {t.shape}, not ({v}, 4): ignored")
        return None
    return np.concatenate([geometry.unit(t[:, :3]), np.where(t[:, 3:] < 0, -1.0, 1.0)], axis=1)


def _float_attr(ctx, index, width, what, count=None) -> np.ndarray:
    a = ctx.acc.read(index, as_float=True, what=what)
    if width is not None and a.shape[1:] != (width,):
        ctx.fail(f"{what}: accessor {index} has {a.shape[1:]} components, expected {width}")
    if count is not None and len(a) != count:
        ctx.fail(f"{what}: accessor {index} has {len(a)} elements, POSITION has {count}")
    return a.astype(np.float64)


def _influences(ctx, attrs, what: str, v: int, joint_count: int):
    j_parts, w_parts = [], []
    for n in range(8):  # any number of sets is read; more than two are reduced to the 8 largest
        ji, wi = _attribute(attrs, f"JOINTS_{n}"), _attribute(attrs, f"WEIGHTS_{n}")
        if ji is None and wi is None:
            break
        if ji is None or wi is None:
            ctx.fail(f"{what} has {'JOINTS' if ji is not None else 'WEIGHTS'}_{n} without its pair")
        j = ctx.acc.read(ji, as_float=False, what=f"{what} JOINTS_{n}")
        if j.dtype.kind not in "ui" or j.shape[1:] != (4,):
            ctx.fail(f"{what} JOINTS_{n} must be VEC4 unsigned integers")
        w = _float_attr(ctx, wi, 4, f"{what} WEIGHTS_{n}", v)
        if len(j) != v:
            ctx.fail(f"{what} JOINTS_{n} has {len(j)} elements, POSITION has {v}")
        j = j.astype(np.int64)
        if j.min(initial=0) < 0:  # signed components (the spec says unsigned): -1 is no joint
            if np.any((j < 0) & (w > 0)):
                ctx.fail(f"{what} JOINTS_{n} holds negative joint index {int(j.min())} with a weight")
            j = np.maximum(j, 0)
        j_parts.append(j)
        w_parts.append(w)
    if not j_parts:
        return None, None
    joints = np.concatenate(j_parts, axis=1)
    weights = np.concatenate(w_parts, axis=1)
    if np.any(weights < 0):
        ctx.fail(f"{what} has negative skin weights")
    if joint_count:
        bad = (joints >= joint_count) & (weights > 0)
        if np.any(bad):
            worst = int(joints[bad].max())
            ctx.fail(f"{what} joint index {worst} >= the skin's joint count {joint_count}")
    joints = np.where(joints >= max(joint_count, 1), 0, joints)  # unweighted slots
    return ctx.influence_stats.reduce(joints, weights)


def _base_color_texcoords(ctx, attrs, material, what: str, v: int) -> np.ndarray | None:
    """The texture coordinates the base colour texture reads (its ``texCoord`` set), with its
    KHR_texture_transform applied: quantized files (gltfpack) keep integer UVs and put the scale there."""
    info = _base_color_info(ctx, material)
    ext = info.extensions.get("KHR_texture_transform") if info is not None and info.extensions is not None else None
    index = (ext.texCoord if ext is not None and ext.texCoord is not None else info.texCoord or 0) if info else 0
    accessor = _attribute(attrs, f"TEXCOORD_{index}")
    if accessor is None:
        return None
    uv = _float_attr(ctx, accessor, 2, f"{what} TEXCOORD_{index}", v)
    if ext is None:
        return uv
    offset = np.asarray(ext.offset if ext.offset is not None else [0.0, 0.0])
    scale = np.asarray(ext.scale if ext.scale is not None else [1.0, 1.0])
    c, s = np.cos(ext.rotation or 0.0), np.sin(ext.rotation or 0.0)
    scaled = uv * scale
    # the spec's T * R * S with R = [[c, s], [-s, c]]
    return np.stack([c * scaled[:, 0] + s * scaled[:, 1], -s * scaled[:, 0] + c * scaled[:, 1]], axis=1) + offset


def _base_color_info(ctx, material):
    if material is None or not 0 <= material < len(ctx.g.materials or []):
        return None
    pbr = ctx.g.materials[material].pbrMetallicRoughness
    return pbr.baseColorTexture if pbr is not None else None

