"""A solid, lit figure for a skeleton without a mesh (BVH motion capture): octahedral bones and
round joints, sized by bone length, as one skinned primitive.

Each bone is an octahedron from a joint to its child, widest a fifth of the way along, bound
rigidly (weight 1) to the parent joint; each joint is a small ball bound to itself. Built once
in the rest pose, it is drawn by the ordinary GPU skinning path with a palette of world @
inverse(rest world) per joint, so it follows every pose the engine makes (blends, layers, the
shake, springs, LBS or DQS) at no per-frame cost beyond one palette upload.
"""

from __future__ import annotations

import numpy as np

from ..anim.mesh import Primitive, Skin
from ..anim.pose import evaluate

WIDTH = 0.09  # octahedron half-width / bone length
RING_AT = 0.2  # where along the bone it is widest
BALL = 0.55  # joint ball radius / the widest ring of its bones
COLOR = (0.86, 0.83, 0.76, 1.0)


def bone_figure(skeleton) -> tuple[Primitive, Skin]:
    """The figure's primitive (bind space = rest world space) and its skin over every joint."""
    world = evaluate(skeleton, [], None, [0.0]).world[0]
    pos = world[:, :3, 3]
    child = np.flatnonzero(skeleton.parents >= 0)
    parent = skeleton.parents[child]
    length = np.linalg.norm(pos[child] - pos[parent], axis=1)
    size = float(np.ptp(pos, axis=0).max()) if len(pos) > 1 else 1.0
    keep = length > 1e-4 * max(size, 1e-9)
    child, parent, length = child[keep], parent[keep], length[keep]
    parts = [_octahedra(pos[parent], pos[child], length, parent)]
    radius = np.zeros(len(pos))
    np.maximum.at(radius, parent, length * WIDTH * BALL)
    np.maximum.at(radius, child, length * WIDTH * BALL)
    if not len(child):  # lone joints: balls of a size relative to the whole
        radius[:] = 0.02 * max(size, 1.0)
    joints = np.flatnonzero(radius > 0)
    parts.append(_balls(pos[joints], radius[joints], joints))
    p, n, j = (np.concatenate(x) for x in zip(*parts, strict=True))
    prim = Primitive(positions=_ro(p.astype(np.float32)), normals=_ro(n.astype(np.float32)),
                     indices=_ro(np.arange(len(p), dtype=np.uint32)),
                     colors=_ro(np.tile(np.float32(COLOR), (len(p), 1))),
                     joints=_ro(np.stack([j, j, j, j], 1).astype(np.uint16)),
                     weights=_ro(np.tile(np.float32([1, 0, 0, 0]), (len(p), 1))))
    return prim, skeleton_skin(skeleton, world)


def skeleton_skin(skeleton, rest_world: np.ndarray | None = None) -> Skin:
    """A skin over every joint, bound in the rest pose: the figure's palette is world @ inverse(rest)."""
    if rest_world is None:
        rest_world = evaluate(skeleton, [], None, [0.0]).world[0]
    return Skin(name="bone figure", joints=np.arange(skeleton.joint_count, dtype=np.int32),
                inverse_bind=np.linalg.inv(rest_world))


def _frames(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to each unit direction d (B, 3)."""
    helper = np.where(np.abs(d[:, 1:2]) < 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    u = np.cross(d, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return u, np.cross(d, u)


def _octahedra(a: np.ndarray, b: np.ndarray, length: np.ndarray, joint: np.ndarray):
    d = (b - a) / length[:, None]
    u, v = _frames(d)
    w = (length * WIDTH)[:, None]
    ring_c = a + d * (length * RING_AT)[:, None]
    ring = np.stack([ring_c + u * w, ring_c + v * w, ring_c - u * w, ring_c - v * w], axis=1)  # (B, 4, 3)
    k = np.arange(4)
    base = np.stack([np.repeat(a[:, None], 4, 1), ring[:, (k + 1) % 4], ring[:, k]], axis=2)
    tip = np.stack([np.repeat(b[:, None], 4, 1), ring[:, k], ring[:, (k + 1) % 4]], axis=2)
    tris = np.concatenate([base, tip], axis=1)  # (B, 8, 3 corners, 3)
    return _flat(tris, ring_c, joint)


def _flat(tris: np.ndarray, centre: np.ndarray, joint: np.ndarray):
    """Flat-shaded corners, wound counter-clockwise seen from outside (the renderer culls backs)."""
    n = np.cross(tris[..., 1, :] - tris[..., 0, :], tris[..., 2, :] - tris[..., 0, :])
    outward = np.sum(n * (tris.mean(axis=2) - centre[:, None]), axis=-1) >= 0
    tris = np.where(outward[..., None, None], tris, tris[..., ::-1, :])
    n = np.where(outward[..., None], n, -n)
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-30)
    corners = tris.reshape(-1, 3)
    normals = np.repeat(n.reshape(-1, 3), 3, axis=0)
    joints = np.repeat(joint, tris.shape[1] * 3)
    return corners, normals, joints


def _balls(centre: np.ndarray, radius: np.ndarray, joint: np.ndarray):
    unit, faces = _icosphere()
    pts = centre[:, None] + unit[None] * radius[:, None, None]  # (K, V, 3)
    corners = pts[:, faces].reshape(-1, 3)
    normals = np.tile(unit[faces].reshape(-1, 3), (len(centre), 1))  # smooth: the sphere's own normal
    return corners, normals, np.repeat(joint, faces.size)


def _icosphere() -> tuple[np.ndarray, np.ndarray]:
    """A once-subdivided icosahedron (42 vertices, 80 faces), counter-clockwise from outside."""
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
         (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11),
         (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    verts = [np.array(p, float) / np.linalg.norm(p) for p in v]
    cache: dict[tuple[int, int], int] = {}

    def mid(a: int, b: int) -> int:  # build time only: 30 edges
        key = (min(a, b), max(a, b))
        if key not in cache:
            m = verts[a] + verts[b]
            verts.append(m / np.linalg.norm(m))
            cache[key] = len(verts) - 1
        return cache[key]

    faces = []
    for a, b, c in f:
        ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
        faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
    return np.array(verts), np.array(faces)


def _ro(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a
