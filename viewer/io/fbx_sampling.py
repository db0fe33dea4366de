"""Keys that follow ufbx's evaluation of the curves between the file's keys, in the worker (no numpy).

ufbx's bake gives each animated node's T / R / S and each blend channel's weight at the curves'
own key times (linear keys kept, constant keys as steps), while FBX curves are mostly cubic: on a
Mixamo clip keyed at every frame, linear keys at the frames put the skinned vertices 3.9e-3 of the
size off halfway between frames. Node T / R / S become cubic keys with the curves' slopes
(``fit_cubic``, below: few keys added, a quarter of the evaluations); blend weights stay linear
keys (``refine``): every interval between two keys is checked at its midpoint against ufbx's own evaluation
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


# -- cubic keys -------------------------------------------------------------------------------
# An FBX curve is one cubic per key interval (in Euler angles for rotations), smooth inside it. A
# cubic Hermite through an interval's ends with the curve's own one-sided slopes there is off by
# O(h^4), most at the midpoint; a straight line by O(h^2). On mixamo.fbx, keyed at every frame, 94.5%
# of the rotation intervals are within the tolerance as such a Hermite (median 0.003 of it, checked
# at 1/4, 1/2 and 3/4) against 25% as straight lines: the few keys that remain to add cost far fewer
# evaluations than the 120,000 linear keys did. Each interval keeps its own slopes at both ends
# (glTF CUBICSPLINE's in / out tangents), so a kink at a key is kept.

SLOPE_STEP = 1e-5  # of the interval: how far inside its ends the one-sided slopes are taken


def fit_cubic(channels: list[Channel], max_keys: int) -> tuple[list[list], int, bool]:
    """Cubic keys for ``channels``: (per channel its rows (time, in slope, value, out slope), keys
    added, whether a cap stopped it); slopes per second, rotations on one side of the sphere.

    Every interval of the file's keys is checked at its midpoint: where a straight line agrees, its
    slopes are the chord's (the Hermite is that line); else its ends' slopes are taken from the
    curve, and where the Hermite still misses the midpoint, the midpoint becomes a key with its own
    slopes and both halves are checked, down to MAX_DEPTH halvings, ``max_keys`` keys and
    2 * max_keys + CHECKS_FLOOR evaluations (as refine's)."""
    budget = {"keys": max_keys, "checks": 2 * max_keys + CHECKS_FLOOR, "capped": False}
    out = []
    for ch in channels:
        keys = _increasing(_one_side(ch.keys) if ch.path == "r" else ch.keys)
        segments = []  # (start time, start value, out slope, in slope at the end)
        hint = None  # the curve's slope at the interval's start from the left, where it was taken
        for (t0, v0), (t1, v1) in zip(keys, keys[1:], strict=False):
            found, hint = _interval(ch, t0, v0, t1, v1, hint, budget)
            segments += found
        zero = tuple(0.0 for _ in keys[0][1]) if keys else ()
        rows = [(t, segments[k - 1][3] if k else zero, v, s) for k, (t, v, s, _) in enumerate(segments)]
        if keys:
            rows.append((keys[-1][0], segments[-1][3] if segments else zero, keys[-1][1], zero))
        out.append(rows)
    return out, max_keys - budget["keys"], budget["capped"]


def _interval(ch: Channel, t0: float, v0: tuple, t1: float, v1: tuple, hint, budget: dict) -> tuple:
    """(segments from ``t0`` to ``t1``, the curve's slope at ``t1`` from the left where it was taken).

    ``hint``: the slope at ``t0`` from the left; a curve smooth at its key has the same slope on
    the right, so it is tried first (one evaluation fewer) and the right one taken only where the
    Hermite misses with it (a kink at the key)."""
    h = t1 - t0
    chord = tuple((b - a) / h for a, b in zip(v0, v1, strict=True))
    line = [(t0, v0, chord, chord)]
    if h <= MIN_INTERVAL_S:
        return line, None
    if budget["checks"] < 3:
        budget["capped"] = True
        return line, None
    budget["checks"] -= 2
    tm = 0.5 * (t0 + t1)
    vm = ch.evaluate(tm)
    if ch.agrees(v0, v1, vm, ch.tolerance):
        return line, None
    s1 = _slope(ch, t1, v1, -h)
    if hint is not None and _hermite_agrees(ch, (t0, v0, hint), (t1, v1, s1), vm):
        return [(t0, v0, hint, s1)], s1
    budget["checks"] -= 1
    s0 = _slope(ch, t0, v0, h)
    return _segments(ch, (t0, v0, s0), (t1, v1, s1), tm, vm, 0, budget), s1


def _increasing(keys: list) -> list:
    """Keys at strictly increasing times, the first of equal ones kept (as the parent keeps them)."""
    out = keys[:1]
    for key in keys[1:]:
        if key[0] > out[-1][0]:
            out.append(key)
    return out


def _segments(ch: Channel, start: tuple, end: tuple, tm: float, vm: tuple, depth: int, budget: dict) -> list:
    """The Hermite from ``start`` to ``end`` (each (time, value, slope)) as segments, split at its
    midpoint (evaluated: ``vm``) until it agrees there."""
    (t0, v0, s0), (t1, _, s1) = start, end
    if _hermite_agrees(ch, start, end, vm):
        return [(t0, v0, s0, s1)]
    if depth + 1 >= MAX_DEPTH:
        return [(t0, v0, s0, s1)]  # a jump inside the interval never agrees
    if budget["keys"] < 1 or budget["checks"] < 4:
        budget["capped"] = True
        return [(t0, v0, s0, s1)]
    budget["keys"] -= 1
    budget["checks"] -= 4
    if ch.path == "r":
        vm = _aligned(vm, v0)
    left, right = _slope(ch, tm, vm, t0 - tm), _slope(ch, tm, vm, t1 - tm)
    ta, tb = 0.5 * (t0 + tm), 0.5 * (tm + t1)
    return (_segments(ch, start, (tm, vm, left), ta, ch.evaluate(ta), depth + 1, budget)
            + _segments(ch, (tm, vm, right), end, tb, ch.evaluate(tb), depth + 1, budget))


def _slope(ch: Channel, t: float, v: tuple, toward: float) -> tuple:
    """The curve's slope at ``t`` on the side of ``toward`` (an offset in seconds), per second."""
    d = SLOPE_STEP * toward
    w = ch.evaluate(t + d)
    k = 1.0 / d
    if ch.path == "r":  # written out: this runs about twice per key interval
        if _dot(w, v) < 0.0:  # -w: the sample on the key's side of the sphere
            return ((-w[0] - v[0]) * k, (-w[1] - v[1]) * k, (-w[2] - v[2]) * k, (-w[3] - v[3]) * k)
        return ((w[0] - v[0]) * k, (w[1] - v[1]) * k, (w[2] - v[2]) * k, (w[3] - v[3]) * k)
    return tuple([(b - a) * k for a, b in zip(v, w, strict=True)])


def _hermite_agrees(ch: Channel, start: tuple, end: tuple, vm: tuple) -> bool:
    """Whether the Hermite from ``start`` to ``end`` (each (time, value, slope)) is within the
    tolerance of ``vm`` at its midpoint: (v0 + v1) / 2 + h (s0 - s1) / 8."""
    (t0, v0, s0), (t1, v1, s1) = start, end
    q = 0.125 * (t1 - t0)
    if ch.path == "r":
        x = 0.5 * (v0[0] + v1[0]) + q * (s0[0] - s1[0])
        y = 0.5 * (v0[1] + v1[1]) + q * (s0[1] - s1[1])
        z = 0.5 * (v0[2] + v1[2]) + q * (s0[2] - s1[2])
        w = 0.5 * (v0[3] + v1[3]) + q * (s0[3] - s1[3])
        n = math.sqrt(x * x + y * y + z * z + w * w)
        return 1.0 - abs(x * vm[0] + y * vm[1] + z * vm[2] + w * vm[3]) / n <= 0.125 * ch.tolerance * ch.tolerance
    tolerance = ch.tolerance
    for a, b, c, d, m in zip(v0, v1, s0, s1, vm, strict=True):
        if abs(0.5 * (a + b) + q * (c - d) - m) > tolerance:
            return False
    return True


def _one_side(keys: list) -> list:
    """Rotation keys each on the side of the sphere of the one before (the Hermite has no shortest arc)."""
    out = keys[:1]
    for t, q in keys[1:]:
        out.append((t, _aligned(q, out[-1][1])))
    return out


def _dot(a: tuple, b: tuple) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]


def _aligned(q: tuple, ref: tuple) -> tuple:
    return tuple(-x for x in q) if _dot(q, ref) < 0.0 else q
