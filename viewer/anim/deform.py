"""Posed points: the one CPU path from a pose to a primitive's drawn vertices, morph then skin.

Camera framing (the window's load-time fit and F), the up-axis guess, the bounds over a clip,
the API's posed vertices and the renderer's CPU path all ask a `Deformer`, so they agree: the
pose's morph weights move the vertices first (glTF: position = base + sum_t w_t d_t), then the
skin's palettes (linear or dual quaternions, optionally limited to k influences) or, for a rigid
mesh, its node's world matrix. Normals and tangents are computed only when asked for. Every
result keeps the pose's leading batch axis N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .morph import apply
from .skinning import (
    cofactor3,
    cpu_skin,
    cpu_skin_dqs,
    dual_quaternions,
    limit_influences,
    skin_tangents,
    skin_tangents_dqs,
    unit_vectors,
)
from .transform import transform_points


@dataclass(frozen=True)
class Deformed:
    """One primitive's posed vertices: (N, V, 3) positions; normals (N, V, 3) and tangents (N, V, 4)
    when asked for (else None)."""

    positions: np.ndarray
    normals: np.ndarray | None = None
    tangents: np.ndarray | None = None


class Deformer:
    """Morphs, then skins, the primitives of one model in one (batched) pose.

    ``palettes`` (per skin, (N, K, 4, 4)) default to the pose's; the renderer passes its own list,
    which ends with the bone figure's skin. ``skinning`` is "linear" (also "lbs") or "dqs";
    ``max_influences`` keeps the k largest weights per vertex (None: all of them).
    """

    def __init__(self, model, pose, *, palettes=None, skinning: str = "linear", max_influences: int | None = None):
        self.model, self.pose = model, pose
        self.palettes = list(pose.palettes if palettes is None else palettes)
        self.dqs = skinning == "dqs"
        self.max_influences = max_influences
        self._dq: dict[int, np.ndarray] = {}
        self.count = len(pose.world)

    def weights(self, mesh) -> np.ndarray | None:
        """The mesh's (N, T) morph weights in this pose (the rest weights where the pose has none);
        None for a mesh without targets."""
        if not mesh.target_count:
            return None
        layout = self.model.skeleton.morph
        w = self.pose.morph_weights
        flat = np.broadcast_to(layout.rest, (self.count, layout.size)) if w is None else w
        return np.asarray(flat[:, layout.slots(mesh.node)], np.float64)

    def primitive(self, mesh, prim, *, step: int = 1, normals: bool = False, tangents: bool = False,
                  node_space: bool = False) -> Deformed:
        """``prim`` of ``mesh`` posed: every ``step``-th vertex; a rigid mesh's vertices left in its node's
        space with ``node_space`` (the renderer draws them with the node's matrix), else in the world."""
        w = self.weights(mesh)
        p, n, t = self._morphed(prim, w, step, normals, tangents)
        if mesh.skin is not None and prim.skinned:
            return self._skinned(mesh.skin, prim, step, p, n, t)
        p = _batched(p, self.count)
        n = None if n is None else _batched(n, self.count)
        t = None if t is None else _batched(t, self.count)
        if node_space:
            return Deformed(p, n, t)
        world = self.pose.world[:, mesh.node]  # (N, 4, 4)
        basis = world[:, :3, :3]
        p = transform_points(world[:, None], p)
        flip = np.where(np.linalg.det(basis) < 0, -1.0, 1.0)[:, None, None]  # mirrored: keep facing out
        if n is not None:  # normals by the cofactor (the inverse transpose without a divide)
            n = unit_vectors(np.einsum("nij,nvj->nvi", cofactor3(basis), n) * flip)
        if t is not None:  # a direction in the surface: by the matrix itself
            xyz = unit_vectors(np.einsum("nij,nvj->nvi", basis, t[..., :3]))
            t = np.concatenate([xyz, t[..., 3:] * flip], axis=-1)
        return Deformed(p, n, t)

    def _morphed(self, prim, w, step, normals, tangents):
        """Every ``step``-th vertex's position (and normal / tangent) after the morph, (V, D) or (N, V, D);
        normals and tangents unnormalised, as the shader leaves them before skinning."""
        targets = prim.targets if w is not None else None

        def morphed(base, deltas):
            base = np.asarray(base[::step], np.float64)
            return base if targets is None or deltas is None else apply(base, deltas[:, ::step], w)

        p = morphed(prim.positions, None if targets is None else targets.positions)
        n = morphed(prim.normals, None if targets is None else targets.normals) if normals else None
        t = None
        if tangents and prim.tangents is not None:
            t = np.asarray(prim.tangents[::step], np.float64)
            xyz = morphed(prim.tangents[:, :3], None if targets is None else targets.tangents)
            t = np.concatenate([xyz, np.broadcast_to(t[:, 3:], xyz.shape[:-1] + (1,))], axis=-1)
        return p, n, t

    def _skinned(self, skin: int, prim, step, p, n, t) -> Deformed:
        joints, weights = prim.joints[::step], prim.weights[::step]
        if self.max_influences is not None:
            joints, weights = limit_influences(joints, weights, self.max_influences)
        if self.dqs:
            dq = self._dq.get(skin)
            if dq is None:
                dq = self._dq[skin] = dual_quaternions(self.palettes[skin])
            p, n = cpu_skin_dqs(p, joints, weights, dq, n)
            t = None if t is None else skin_tangents_dqs(t, joints, weights, dq)
        else:
            pal = self.palettes[skin]
            p, n = cpu_skin(p, joints, weights, pal, n)
            t = None if t is None else skin_tangents(t, joints, weights, pal)
        return Deformed(_batched(p, self.count), None if n is None else _batched(n, self.count),
                        None if t is None else _batched(t, self.count))

    def drawn(self, limit: int | None = None):
        """(mesh, primitive, (N, V', 3) positions) for every primitive the scene draws, at most about
        ``limit`` vertices of each (None: all)."""
        for mesh in self.model.meshes:
            if not mesh.in_scene:
                continue
            for prim in mesh.primitives:
                step = 1 if limit is None else max(1, prim.vertex_count // limit)
                yield mesh, prim, self.primitive(mesh, prim, step=step).positions

    def extents(self, limit: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Per pose (N, 3) min and max of the drawn vertices; the joints' positions where nothing is drawn."""
        lo, hi = np.full((self.count, 3), np.inf), np.full((self.count, 3), -np.inf)
        for _, _, p in self.drawn(limit):
            if p.shape[1]:
                lo, hi = np.minimum(lo, p.min(1)), np.maximum(hi, p.max(1))
        if not np.all(np.isfinite(lo)):  # nothing drawn: the joints instead
            pts = self.pose.world[..., :3, 3]
            lo, hi = pts.min(1), pts.max(1)
        return lo, hi


def _batched(a: np.ndarray, n: int) -> np.ndarray:
    """(V, D) or (N, V, D) -> (N, V, D) (a read-only broadcast where it was one row for every pose)."""
    a = np.asarray(a, np.float64)
    return a if a.ndim == 3 and len(a) == n else np.broadcast_to(a, (n,) + a.shape[-2:])
