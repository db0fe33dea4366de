"""DirectX .x meshes: polygons fanned into triangles, vertices split where normals differ, one
primitive per material, positions and normals mirrored into the viewer's right-handed space."""

from __future__ import annotations

import numpy as np

from ..anim.mesh import Primitive, SkinnedMesh
from . import geometry
from .reader_common import f32, read_only
from .xfile_materials import material_list
from .xfile_objects import XObject
from .xfile_skins import read_skin

KNOWN_MESH_CHILDREN = {"MeshNormals", "MeshTextureCoords", "MeshVertexColors", "MeshMaterialList",
                       "XSkinMeshHeader", "SkinWeights", "VertexDuplicationIndices", "FVFData", "DeclData"}
MIRROR_Z = np.array([1.0, 1.0, -1.0])


def read_mesh(ctx, node: int, mesh: XObject, skins: list) -> SkinnedMesh | None:
    nums = mesh.nums
    what = f"Mesh {mesh.name!r}" if mesh.name else f"the mesh on frame {ctx.names[node]!r}"
    if len(nums) < 2:
        ctx.fail(f"{what} has no vertex data")
    nv = ctx.count(nums[0], f"{what} vertex count", (len(nums) - 2) // 3)  # the face count follows
    positions = nums[1:1 + 3 * nv].reshape(nv, 3)
    nf = ctx.count(nums[1 + 3 * nv], f"{what} face count", len(nums))
    ctx.budget.charge(nv * 200 + nf * 64, what)  # its share of the decoded arrays
    counts, flat, _ = _faces(ctx, nums, 2 + 3 * nv, nf, what)
    flat = ctx.indices(flat, nv, f"{what}: face vertex")
    tri_face, corners = _fan_corners(counts)
    corner_pos = flat[corners]
    for child in mesh.children:
        if isinstance(child, XObject) and child.type not in KNOWN_MESH_CHILDREN:
            ctx.warn_once(f"mesh:{child.type}", f"skipped unknown data object {child.type!r} in a mesh")
    normals_src, normal_idx = _mesh_normals(ctx, mesh, what, counts, corners)
    face_material, materials = material_list(ctx, mesh, nf, what)
    tri, first, vpos = _split_vertices(corner_pos, normal_idx, 0 if normals_src is None else len(normals_src))
    out_pos = positions[vpos] * MIRROR_Z
    tri = tri[:, [0, 2, 1]]  # the mirror reverses the winding
    if normal_idx is not None:
        out_nrm = geometry.unit(normals_src[normal_idx.reshape(-1)[first]] * MIRROR_Z)
    else:
        out_nrm = geometry.smooth_normals(out_pos, tri.reshape(-1))
    uv_src, color_src = _mesh_uvs(ctx, mesh, what, nv), _mesh_colors(ctx, mesh, what, nv)
    skin_index, joints, weights = read_skin(ctx, mesh, node, nv, vpos, what, skins)
    per_vertex = {"positions": out_pos, "normals": out_nrm,
                  "texcoords": None if uv_src is None else uv_src[vpos],
                  "colors": None if color_src is None else color_src[vpos], "joints": joints, "weights": weights}
    prims = _primitives_by_material(tri, face_material[tri_face], materials, per_vertex)
    if not prims:
        return None
    return SkinnedMesh(name=mesh.name or ctx.names[node], node=node, primitives=tuple(prims), skin=skin_index,
                       source_node=node)


def _faces(ctx, nums: np.ndarray, start: int, count: int, what: str):
    """Face lists (k; i0, ..., ik-1) from ``start``: (counts (F,), flat indices, end position)."""
    if count == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), start
    if start + 4 * count <= len(nums) and np.all(nums[start:start + 4 * count:4] == 3):
        block = nums[start:start + 4 * count].reshape(count, 4)  # all triangles: no scan needed
        return np.full(count, 3, np.int64), block[:, 1:].reshape(-1), start + 4 * count
    counts, flat, pos = np.empty(count, np.int64), [], start
    for f in range(count):  # mixed polygons: one step per face, not per number
        if pos >= len(nums):
            ctx.fail(f"{what}: face {f} of {count} is missing")
        k = nums[pos]
        if k < 3 or k != int(k) or pos + 1 + k > len(nums):
            ctx.fail(f"{what}: face {f} has {k:g} indices")
        k = int(k)
        counts[f] = k
        flat.append(nums[pos + 1:pos + 1 + k])
        pos += 1 + k
    return counts, np.concatenate(flat), pos


def _fan_corners(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fan triangulation: each triangle's face (T,) and its corners as positions in the flat face list (T, 3)."""
    if not len(counts):  # no faces: concatenating [0] below would give one start too many
        return np.zeros(0, np.int64), np.zeros((0, 3), np.int64)
    face_start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    tri_face = np.repeat(np.arange(len(counts)), counts - 2)
    within = np.arange(len(tri_face)) - np.repeat(np.concatenate([[0], np.cumsum(counts - 2)[:-1]]), counts - 2)
    start = face_start[tri_face]
    return tri_face, np.stack([start, start + within + 1, start + within + 2], axis=1)


def _mesh_normals(ctx, mesh: XObject, what: str, counts: np.ndarray, corners: np.ndarray):
    """(normals (N, 3), per-corner normal index (T, 3)) from MeshNormals, or (None, None)."""
    for mn in mesh.objects("MeshNormals")[:1]:
        n = mn.nums
        if len(n) < 2:
            ctx.fail(f"{what}: MeshNormals holds {len(n)} numbers")
        nn = ctx.count(n[0], f"{what} normal count", (len(n) - 2) // 3)  # the face count follows
        normals = n[1:1 + 3 * nn].reshape(nn, 3)
        nfn = ctx.count(n[1 + 3 * nn], f"{what} normal face count", len(n))
        ncounts, nflat, _ = _faces(ctx, n, 2 + 3 * nn, nfn, f"{what} MeshNormals")
        if nfn != len(counts) or not np.array_equal(ncounts, counts):
            ctx.warn_once("normals:faces", f"{what}: MeshNormals faces do not match the mesh; normals recomputed")
            return None, None
        return normals, ctx.indices(nflat, nn, f"{what}: MeshNormals normal")[corners]
    return None, None


def _mesh_uvs(ctx, mesh: XObject, what: str, nv: int):
    for tc in mesh.objects("MeshTextureCoords")[:1]:
        n = ctx.count(tc.nums[0], f"{what} texture coordinate count", (len(tc.nums) - 1) // 2)
        if n != nv:
            ctx.warn_once("uv", f"{what}: {n} texture coordinates for {nv} vertices; ignored")
            return None
        return tc.nums[1:1 + 2 * n].reshape(n, 2)
    return None


def _mesh_colors(ctx, mesh: XObject, what: str, nv: int):
    for vc in mesh.objects("MeshVertexColors")[:1]:
        n = ctx.count(vc.nums[0], f"{what} vertex colour count", (len(vc.nums) - 1) // 5)
        rows = vc.nums[1:1 + 5 * n].reshape(n, 5)
        colors = np.ones((nv, 4))
        colors[ctx.indices(rows[:, 0], nv, f"{what}: MeshVertexColors vertex")] = rows[:, 1:]
        return colors
    return None


def _split_vertices(corner_pos: np.ndarray, normal_idx, normal_count: int):
    """One vertex per distinct (position, normal) pair: (triangles (T, 3) of new vertices, the first corner of
    each new vertex, its source position)."""
    key = corner_pos.reshape(-1) if normal_idx is None else \
        corner_pos.reshape(-1).astype(np.int64) * (normal_count + 1) + normal_idx.reshape(-1)
    uniq, inverse = np.unique(key, return_inverse=True)
    first = np.zeros(len(uniq), np.int64)
    first[inverse] = np.arange(len(key))
    return inverse.reshape(-1, 3), first, corner_pos.reshape(-1)[first]


def _primitives_by_material(tri: np.ndarray, tri_slot: np.ndarray, materials: list[int], per_vertex: dict):
    prims = []
    for slot, mat in enumerate(materials):
        tris = tri[tri_slot == slot]
        if not len(tris):
            continue
        used, local = np.unique(tris.reshape(-1), return_inverse=True)
        attr = {k: None if v is None else v[used] for k, v in per_vertex.items()}
        prims.append(Primitive(
            positions=f32(attr["positions"]), normals=f32(attr["normals"]), indices=read_only(local.astype(np.uint32)),
            texcoords=None if attr["texcoords"] is None else f32(attr["texcoords"]),
            colors=None if attr["colors"] is None else f32(attr["colors"]),
            joints=None if attr["joints"] is None else read_only(attr["joints"].astype(np.uint16)),
            weights=None if attr["weights"] is None else f32(attr["weights"]), material=mat))
    return prims
