"""Keys that follow ufbx's evaluation of the curves between the file's keys, in the worker (no numpy).

ufbx's bake gives each animated node's T / R / S and each blend channel's weight at the curves'
own key times (linear keys kept, constant keys as steps). The runtime interpolates linearly
(slerp for rotations) between keys, while FBX curves are mostly cubic: on a Mixamo clip keyed at
every frame the skinned vertices were 3.9e-3 of the size off halfway between frames. So every
interval between two keys is checked at its midpoint against ufbx's own evaluation
(``evaluate_transform``, ``evaluate_blend_weight``); where the interpolated value is off by more
than the tolerance the midpoint becomes a key and both halves are checked, breadth first over
the whole stack, until every interval agrees, MAX_DEPTH halvings are reached (a jump inside an
interval never agrees) or the key cap the parent passed (from the load's Budget) is spent.

Why this and not a denser uniform resample: the keys go where the curves bend (a held pose costs
nothing; on the Mixamo clip the midpoint of keys a frame apart is off by up to 0.08 rad, median
1e-3), and each added key is checked against ufbx. ufbx's own bake at 8x the frame rate was
measured: 194,000 samples (1.2 s to read into Python) and still 4.7e-4 of the size off between
its samples there.

Tolerances are displacements, TOLERANCE of the scene's size: a translation directly; an angle or
a scale error e at a node moves what hangs from it by about e * reach, so those get TOLERANCE *
size / reach (reach: a bound on how far the node's descendants lie, at least its bone).
"""

from __future__ import annotations

import math

TOLERANCE = 1.5e-5  # of the size, per node: a chain's errors add up (1e-5 gave 3.8e-5 of the size on Mixamo)
MAX_DEPTH = 6  # halvings of one key interval: down to 1/64 of it
MIN_INTERVAL_S = 1e-6  # shorter intervals (ufbx's step keys) are left alone
CHECKS_FLOOR = 100_000  # evaluations allowed beyond two per key the cap allows: a file of a million
# linear keys is not checked for seconds (each evaluation costs about 5 us through the bindings)


class Channel:
    """One animated quantity: its keys (time, value tuple), how to evaluate and compare it."""

    def __init__(self, path: str, keys: list, evaluate, tolerance: float):
        """path: "t", "r" (quaternions, compared by angle), "s" or "w" (blend weights)."""
        self.path, self.keys, self.evaluate, self.tolerance = path, keys, evaluate, tolerance
        self.agrees = _rotation_agrees if path == "r" else _vector_agrees
        self.extra: list = []  # the keys added between ufbx's

    def merged(self) -> list:
        """ufbx's keys and the added ones, in time order."""
        return sorted(self.keys + self.extra) if self.extra else self.keys


def refine(channels: list[Channel], max_keys: int) -> tuple[int, bool]:
    """Add keys to ``channels`` until they follow their curves; (keys added, whether a cap stopped it):
    at most ``max_keys`` keys and 2 * max_keys + CHECKS_FLOOR evaluations."""
    pending = [(ch, t0, v0, t1, v1, 0) for ch in channels
               for (t0, v0), (t1, v1) in zip(ch.keys, ch.keys[1:], strict=False) if t1 - t0 > MIN_INTERVAL_S]
    added, checks = 0, 2 * max_keys + CHECKS_FLOOR
    while pending:
        following = []
        if len(pending) > checks:
            return added, True
        checks -= len(pending)
        push = following.append
        for ch, t0, v0, t1, v1, depth in pending:
            tm = 0.5 * (t0 + t1)
            vm = ch.evaluate(tm)
            if ch.agrees(v0, v1, vm, ch.tolerance):
                continue
            if added >= max_keys:
                return added, True
            ch.extra.append((tm, vm))
            added += 1
            if depth + 1 < MAX_DEPTH:
                push((ch, t0, v0, tm, vm, depth + 1))
                push((ch, tm, vm, t1, v1, depth + 1))
        pending = following
    return added, False


def reaches(scene, hold: list) -> tuple[float, dict[int, float]]:
    """The scene's size (metres: the extent of the nodes' rest positions and the meshes' vertices, at
    least 1 mm) and each node's reach (by typed id)."""
    nodes = _held(scene.nodes, hold)
    position, parent = [], [-1] * len(nodes)
    for i in range(len(nodes)):  # parents from the children lists: node.parent of the root reads freed memory
        node = _held(nodes[i], hold)
        position.append(tuple(_held(node.node_to_world, hold).c3))
        children = _held(node.children, hold)
        for k in range(len(children)):
            parent[int(_held(children[k], hold).typed_id)] = i
    points = list(position)
    meshes = _held(scene.meshes, hold)
    for i in range(len(meshes)):
        values = _held(_held(_held(meshes[i], hold).vertex_position, hold).values, hold)
        if len(values):
            flat = memoryview(values).cast("B").cast("d")
            cols = [flat[k::3] for k in range(3)]
            points += [tuple(min(c) for c in cols), tuple(max(c) for c in cols)]
    lo = [min(p[k] for p in points) for k in range(3)] if points else [0.0] * 3
    hi = [max(p[k] for p in points) for k in range(3)] if points else [0.0] * 3
    size = max(math.dist(lo, hi), 1e-3)
    bone = [math.dist(position[i], position[p]) if p >= 0 else 0.0 for i, p in enumerate(parent)]
    reach = [max(b, 0.01 * size) for b in bone]
    for i in _children_first(parent):  # the farthest descendant, bounded above by the path's bones
        p = parent[i]
        if p >= 0:
            reach[p] = max(reach[p], bone[i] + reach[i])
    return size, dict(enumerate(reach))


def _children_first(parent: list[int]) -> list[int]:
    """Node indices with every node before its parent (a reversed breadth-first order)."""
    children: list[list[int]] = [[] for _ in parent]
    roots = []
    for i, p in enumerate(parent):
        (children[p] if 0 <= p < len(parent) else roots).append(i)
    order, seen = [], set()
    frontier = roots
    while frontier:
        order += [i for i in frontier if i not in seen]
        seen.update(frontier)
        frontier = [c for i in frontier for c in children[i] if c not in seen]
    return order[::-1]


def _held(obj, hold: list):
    hold.append(obj)
    return obj


def _rotation_agrees(a: tuple, b: tuple, mid: tuple, tolerance: float) -> bool:
    """Whether slerp(a, b, 1/2) on the shorter arc (the runtime's sampler: the normalised sum) is
    within ``tolerance`` radians of ``mid``: 1 - |cos(angle / 2)| <= tolerance^2 / 8. Inlined: this
    runs once per interval of every rotation."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    if ax * bx + ay * by + az * bz + aw * bw < 0.0:
        bx, by, bz, bw = -bx, -by, -bz, -bw
    x, y, z, w = ax + bx, ay + by, az + bz, aw + bw
    n = math.sqrt(x * x + y * y + z * z + w * w)
    mx, my, mz, mw = mid
    d = abs(x * mx + y * my + z * mz + w * mw) / n
    return 1.0 - d <= 0.125 * tolerance * tolerance


def _vector_agrees(a: tuple, b: tuple, mid: tuple, tolerance: float) -> bool:
    """Whether the lerp of ``a`` and ``b`` at 1/2 is within ``tolerance`` of ``mid`` in every component."""
    for x, y, m in zip(a, b, mid, strict=True):
        if abs(0.5 * (x + y) - m) > tolerance:
            return False
    return True
