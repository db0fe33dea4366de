"""Damped-spring secondary motion for joint chains (ponytail, antenna, tail).

Each link's tip is a particle pulled toward where the animation puts it
(stiffness), slowed by damping, and held at the bone's length from its
(simulated) base. The joint then turns so its bone points at the particle: the
chain lags, swings and overshoots, then settles back onto the animation.
Integration is semi-implicit Euler at a fixed internal step, with the animated
targets interpolated across each frame, so the motion does not depend on the
frame rate. Batched over N characters; the loop runs over chain links only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import quat
from .skeleton import Skeleton

SUBSTEP = 1.0 / 600.0  # divides 24, 25, 30, 50, 60, 100, 120, 150, 200, 300 fps frames


def chain_from(skeleton: Skeleton, root: int, max_links: int = 32) -> list[int]:
    """root and its first child, that child's first child, ... down to a leaf."""
    parents = skeleton.parents
    chain = [root]
    while len(chain) < max_links:
        kids = np.flatnonzero(parents == chain[-1])
        if len(kids) == 0:
            break
        chain.append(int(kids[0]))
    return chain


@dataclass
class SpringParams:
    stiffness: float = 120.0  # 1/s^2: how hard a tip is pulled back to its animated place
    damping: float = 8.0  # 1/s
    gravity: float = 0.0  # m/s^2 downward pull on the tips (in the model's units)


class SpringChain:
    """State of one chain for N characters; ``update`` changes world matrices in place."""

    def __init__(self, skeleton: Skeleton, chain: list[int], params: SpringParams, batch: int = 1):
        if len(chain) < 2:
            raise ValueError("a spring chain needs at least two joints")
        self.skeleton, self.chain, self.params = skeleton, list(chain), params
        self.batch = batch
        # joints moved by each link's swing, precomputed once (not per frame)
        self.below = [np.flatnonzero(skeleton.subtree_mask(j)) for j in self.chain[:-1]]
        self.reset()

    def reset(self):
        self.pos = None  # (N, L, 3) world positions of the link tips
        self.vel = self.prev_targets = self.prev_root = None
        self.remainder = 0.0

    def update(self, world: np.ndarray, dt: float) -> np.ndarray:
        """Advance by dt and bend the chain in ``world`` (N, J, 4, 4); returns world."""
        links = self.chain
        tips = world[:, links[1:]][..., :3, 3].copy()  # animated tip targets (N, L, 3)
        root = world[:, links[0], :3, 3].copy()
        if self.pos is None:
            self.pos = tips.copy()
            self.vel = np.zeros_like(tips)
            self.prev_targets, self.prev_root = tips.copy(), root.copy()
        if dt > 0:
            self._simulate(tips, root, dt)
        # the state lags the frame by the unfinished part of a substep: draw it extrapolated
        self._bend(world, self.pos + self.vel * self.remainder)
        return world

    def _simulate(self, tips, root, dt):
        p = self.params
        k = min(p.stiffness, 0.8 / SUBSTEP**2)  # keep omega * h below 1: stable
        total = self.remainder + dt
        steps = int(total / SUBSTEP + 1e-9)
        self.remainder = total - steps * SUBSTEP
        gravity = np.array([0.0, -p.gravity, 0.0])
        # bone lengths from the animation (targets are where the animation puts each tip)
        bases = np.concatenate([root[:, None], tips[:, :-1]], axis=1)
        lengths = np.linalg.norm(tips - bases, axis=-1, keepdims=True)
        for s in range(steps):
            a = min((s + 1) * SUBSTEP / total, 1.0)  # animated targets move linearly over the frame
            target = self.prev_targets + (tips - self.prev_targets) * a
            base = self.prev_root + (root - self.prev_root) * a
            self.vel += SUBSTEP * (k * (target - self.pos) - p.damping * self.vel + gravity)
            new = self.pos + SUBSTEP * self.vel
            for li in range(new.shape[1]):  # rigid links, base to tip (a loop over chain links)
                d = new[:, li] - base
                n = np.linalg.norm(d, axis=-1, keepdims=True)
                new[:, li] = np.where(n > 1e-12, base + d / np.maximum(n, 1e-12) * lengths[:, li], new[:, li])
                base = new[:, li]
            self.vel = (new - self.pos) / SUBSTEP
            self.pos = new
        self.prev_targets, self.prev_root = tips, root

    def _bend(self, world: np.ndarray, particles: np.ndarray):
        """Turn each link toward its particle; rotate everything below it with it."""
        links = self.chain
        for li in range(len(links) - 1):  # a loop over chain links, batched over N
            j, child = links[li], links[li + 1]
            base = world[:, j, :3, 3]
            q = _rotation_between(world[:, child, :3, 3] - base, particles[:, li] - base)
            rot = quat.to_matrix(q)  # world-space swing about the link's base
            below = self.below[li]
            w = world[:, below]
            w[..., :3, :3] = rot[:, None] @ w[..., :3, :3]
            w[..., :3, 3] = base[:, None] + np.einsum("nij,nkj->nki", rot, w[..., :3, 3] - base[:, None])
            world[:, below] = w


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Shortest-arc unit quaternions turning directions a into b, (N, 3) -> (N, 4)."""
    a = a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-12)
    b = b / np.maximum(np.linalg.norm(b, axis=-1, keepdims=True), 1e-12)
    c = np.cross(a, b)
    d = np.sum(a * b, axis=-1, keepdims=True)
    q = np.concatenate([c, 1.0 + d], axis=-1)
    # opposite directions: any perpendicular axis
    opposite = d[..., 0] < -0.999999
    if np.any(opposite):
        perp = np.cross(a[opposite], [1.0, 0.0, 0.0])
        small = np.linalg.norm(perp, axis=-1) < 1e-6
        perp[small] = np.cross(a[opposite][small], [0.0, 1.0, 0.0])
        q[opposite] = np.concatenate([perp, np.zeros((len(perp), 1))], axis=-1)
    return quat.normalize(q)
