"""One FBX mesh from the worker's arrays into primitives: fans, split corners, one per material.

FBX stores each attribute (position, normal, uv, colour) as values plus an index per polygon
corner. A vertex here is a distinct combination of those indices, so a seam or a hard edge
splits exactly where the file says it does, and nowhere else. Polygons become triangle fans
(as three.js and the FBX SDK's own triangulation of convex polygons do); faces with fewer than
three corners (points, lines) are not drawn. FBX texture coordinates start at the bottom
left; the runtime's (glTF's) at the top left, so v becomes 1 - v.
"""

from __future__ import annotations

import numpy as np

from ..anim.mesh import Primitive
from . import geometry
from .reader_common import f32, read_only


class MeshBuilder:
    def __init__(self, ctx, k: int, info: dict, material_count: int):
        self.r, self.k, self.info = ctx, k, info
        self.material_count = material_count
        self.what = f"mesh {info.get('name') or k!r}"

    def fail(self, problem: str):
        self.r.fail(f"{self.what}: {problem}")

    def attribute(self, name: str, corners: int):
        if name not in self.info.get("attributes", []):
            return None, None
        values = self.r.array(name, self.k, finite=True)
        index = self.r.array(name + "_idx", self.k).astype(np.int64)
        if len(index) != corners:
            self.fail(f"{name} has {len(index)} indices for {corners} polygon corners")
        if len(index) and (index.min() < 0 or index.max() >= len(values)):
            self.fail(f"a polygon corner uses {name} {int(index.max())} of {len(values)}")
        return values, index

    def build(self):
        """(primitives, per primitive the FBX vertex of each of its vertices) or None when nothing is drawn."""
        faces = self.r.array("faces", self.k).astype(np.int64)
        if "pos" not in self.info.get("attributes", []):
            return None
        corners = len(self.r.array("pos_idx", self.k))
        pos, pos_idx = self.attribute("pos", corners)
        begin, count = faces[:, 0], faces[:, 1]
        if len(faces) and (begin.min() < 0 or np.any(begin + count > corners) or count.min() < 0):
            self.fail("a polygon's corners lie outside the index list")
        drawn = count >= 3
        if not drawn.all():
            self.r.warnings.append(f"{self.what}: {int((~drawn).sum())} point or line faces not drawn")
        tri_corners, tri_face = _fans(begin, count, drawn)
        if not len(tri_corners):
            return None
        attrs = {"pos": (pos, pos_idx)}
        for name in ("nrm", "uv", "col"):
            attrs[name] = self.attribute(name, corners)
        key_cols = [idx for _, idx in attrs.values() if idx is not None]
        used = tri_corners.reshape(-1)
        inverse, first = _distinct(np.stack([c[used] for c in key_cols], axis=1))
        tri = inverse.reshape(-1, 3)
        corner = used[first]  # one source corner per output vertex
        positions = pos[pos_idx[corner]]
        nrm, nrm_idx = attrs["nrm"]
        normals = geometry.unit(nrm[nrm_idx[corner]]) if nrm is not None \
            else geometry.smooth_normals(positions, tri.reshape(-1))
        uv, uv_idx = attrs["uv"]
        uvs = None if uv is None else uv[uv_idx[corner]] * [1.0, -1.0] + [0.0, 1.0]
        col, col_idx = attrs["col"]
        colors = None if col is None else np.clip(col[col_idx[corner]], 0.0, 1.0)
        return self._split(tri, tri_face, positions, normals, uvs, colors, pos_idx[corner])

    def _split(self, tri, tri_face, positions, normals, uvs, colors, fbx_vertex):
        face_mat = self.r.array("face_mat", self.k).astype(np.int64)
        slots = self.info.get("materials", [])
        nface = int(tri_face.max()) + 1 if len(tri_face) else 0
        if len(face_mat) < nface:
            face_mat = np.zeros(nface, np.int64) if not len(face_mat) else \
                np.concatenate([face_mat, np.full(nface - len(face_mat), face_mat[-1])])
        tri_slot = face_mat[tri_face] if slots else np.zeros(len(tri_face), np.int64)
        if slots and (tri_slot.min() < 0 or tri_slot.max() >= len(slots)):
            self.fail(f"a polygon uses material slot {int(tri_slot.max())} of {len(slots)}")
        prims, sources = [], []
        for slot in np.unique(tri_slot):
            tris = tri[tri_slot == slot]
            keep, local = np.unique(tris.reshape(-1), return_inverse=True)
            mat = slots[slot] if slots else None
            if mat is not None and not 0 <= mat < self.material_count:
                mat = None
            prims.append(Primitive(
                positions=f32(positions[keep]), normals=f32(normals[keep]),
                indices=read_only(local.astype(np.uint32)),
                texcoords=None if uvs is None else f32(uvs[keep]),
                colors=None if colors is None else f32(colors[keep]), material=mat))
            sources.append(fbx_vertex[keep])
        return prims, sources


def _fans(begin: np.ndarray, count: np.ndarray, drawn: np.ndarray):
    """Corner indices (T, 3) of every polygon's triangle fan, and each triangle's face."""
    face = np.flatnonzero(drawn)
    n_tri = count[face] - 2
    tri_face = np.repeat(face, n_tri)
    within = np.arange(len(tri_face)) - np.repeat(np.cumsum(n_tri) - n_tri, n_tri)
    b = begin[tri_face]
    return np.stack([b, b + within + 1, b + within + 2], axis=1), tri_face


def _distinct(keys: np.ndarray):
    """Row ids of distinct index tuples: (inverse per row, first row of each id)."""
    span = keys.max(axis=0).astype(np.float64) + 1 if len(keys) else np.ones(keys.shape[1])
    if np.prod(span) < 2.0 ** 62:  # pack into one integer: a 1-D unique is several times faster
        radix = np.concatenate([np.cumprod(span[::-1])[::-1][1:], [1]]).astype(np.int64)
        uniq, first, inverse = np.unique(keys @ radix, return_index=True, return_inverse=True)
    else:
        uniq, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    return inverse.reshape(-1), first

