"""Blend spaces: clips placed at points of a 1-D or 2-D parameter space, weighted by where the input is.

The shapes every engine ships (Godot's AnimationNodeBlendSpace1D / 2D, Unity's 1D and 2D
freeform cartesian blend trees, Unreal's blend spaces):

- ``BlendSpace1D``: points sorted along the axis, the input weighted linearly between its two
  neighbours (held at the ends; across the ends when the axis wraps).
- ``BlendSpace2D``: a Delaunay triangulation of the points (Bowyer-Watson, below), barycentric
  weights in the triangle that holds the input; outside the hull, the nearest point on the hull's
  edges, weighted linearly between that edge's two ends (Unity's "freeform cartesian").
- ``DirectionalBlendSpace``: Unity's "freeform directional", for samples that are velocities.

The triangulation and every distance are taken on axes normalised to [0, 1] by their min / max, so
a speed axis in m/s and a direction in degrees weigh alike. ``Axis`` holds the per-axis min / max,
snap (the input rounded to a grid) and wrap (the input taken modulo the range: a direction).
``Smoother`` is the input smoothing: the value approaches its target exponentially with a time
constant, the same wherever the steps fall for a held target. Each sample carries a rate scale
(how fast its clip plays), which the sync rules (anim/sync.py) read.

Pure numpy; weights come back in the samples' declaration order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

EPS = 1e-9


@dataclass(frozen=True)
class Axis:
    """One axis of a blend space: its range, an optional snap step and wrap-around."""

    min: float = 0.0
    max: float = 1.0
    snap: float = 0.0  # 0: continuous; else the input is rounded to a multiple of it (from min)
    wrap: bool = False  # the input is taken modulo (max - min): min and max are the same place
    smoothing: float = 0.0  # seconds: the input's time constant (0: it follows at once)

    def __post_init__(self):
        if not (math.isfinite(self.min) and math.isfinite(self.max)) or self.max <= self.min:
            raise ValueError(f"axis range [{self.min}, {self.max}]: max must be above min")
        if self.snap < 0 or self.smoothing < 0:
            raise ValueError("axis snap and smoothing must be >= 0")

    @property
    def span(self) -> float:
        return self.max - self.min

    def clamp(self, x: float) -> float:
        """The input as the space reads it: snapped, then wrapped into [min, max) or held in [min, max]."""
        x = float(x)
        if self.snap > 0:
            x = self.min + round((x - self.min) / self.snap) * self.snap
        if self.wrap:
            return self.min + (x - self.min) % self.span
        return min(max(x, self.min), self.max)

    def normalise(self, x):
        return (np.asarray(x, float) - self.min) / self.span


class Smoother:
    """Exponential input smoothing: each step moves the value (1 - exp(-dt / tau)) of the way to the
    target, so a held target is approached the same however the time is cut into steps."""

    def __init__(self, axis: Axis, value: float | None = None):
        self.axis = axis
        self.value = value

    def step(self, target: float, dt: float) -> float:
        target = self.axis.clamp(target)
        if self.value is None or self.axis.smoothing <= 0:
            self.value = target
            return target
        diff = target - self.value
        if self.axis.wrap:  # the short way round
            diff = (diff + 0.5 * self.axis.span) % self.axis.span - 0.5 * self.axis.span
        self.value = self.axis.clamp(self.value + diff * (1.0 - math.exp(-max(dt, 0.0) / self.axis.smoothing)))
        return self.value


@dataclass(frozen=True)
class Sample:
    """A clip (any key: a name, an index) at a point of the space, played at ``rate`` x its speed."""

    key: object
    position: tuple[float, ...]
    rate: float = 1.0


class BlendSpace1D:
    def __init__(self, samples: list[Sample], axis: Axis | None = None):
        if not samples:
            raise ValueError("a blend space needs at least one sample")
        xs = [float(s.position[0]) for s in samples]
        self.samples = list(samples)
        self.axis = axis if axis is not None else Axis(min(xs), max(xs) if max(xs) > min(xs) else min(xs) + 1)
        self.order = np.argsort(xs, kind="stable")
        self.xs = np.asarray(xs)[self.order]
        if len(self.xs) > 1 and np.any(np.diff(self.xs) <= EPS):
            raise ValueError("two blend-space samples at the same point")

    def weights(self, x: float) -> np.ndarray:
        """(S,) weights summing to 1 for input ``x`` (clamped, snapped, wrapped by the axis)."""
        x = self.axis.clamp(x)
        w = np.zeros(len(self.samples))
        xs, order = self.xs, self.order
        if len(xs) == 1:
            w[order[0]] = 1.0
            return w
        if self.axis.wrap and (x < xs[0] or x > xs[-1]):
            span = self.axis.span
            lo, hi = xs[-1], xs[0] + span  # the segment across the wrap
            u = (x if x >= lo else x + span) - lo
            f = u / (hi - lo) if hi - lo > EPS else 0.0
            w[order[-1]], w[order[0]] = 1.0 - f, f
            return _clean(w)
        if x <= xs[0]:
            w[order[0]] = 1.0
            return w
        if x >= xs[-1]:
            w[order[-1]] = 1.0
            return w
        i = int(np.searchsorted(xs, x, side="right")) - 1
        f = (x - xs[i]) / (xs[i + 1] - xs[i])
        w[order[i]], w[order[i + 1]] = 1.0 - f, f
        return _clean(w)


class BlendSpace2D:
    """Points triangulated (Delaunay); barycentric weights inside, the nearest hull edge outside."""

    def __init__(self, samples: list[Sample], axes: tuple[Axis, Axis] | None = None):
        if not samples:
            raise ValueError("a blend space needs at least one sample")
        pts = np.array([[float(s.position[0]), float(s.position[1])] for s in samples])
        self.samples = list(samples)
        if axes is None:
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            axes = tuple(Axis(float(lo[k]), float(hi[k]) if hi[k] > lo[k] else float(lo[k]) + 1) for k in (0, 1))
        self.axes = axes
        self.points = pts
        self.unit = np.stack([axes[0].normalise(pts[:, 0]), axes[1].normalise(pts[:, 1])], axis=1)
        d = np.linalg.norm(self.unit[:, None] - self.unit[None], axis=-1) + np.eye(len(pts))
        if len(pts) > 1 and d.min() <= EPS:
            raise ValueError("two blend-space samples at the same point")
        self.triangles = delaunay(self.unit)
        self.edges = hull_edges(self.triangles) if len(self.triangles) else _chain(self.unit)

    def weights(self, x: float, y: float) -> np.ndarray:
        """(S,) weights summing to 1 for the input (x, y) (each axis clamped, snapped, wrapped)."""
        p = np.array([self.axes[0].normalise(self.axes[0].clamp(x)), self.axes[1].normalise(self.axes[1].clamp(y))])
        w = np.zeros(len(self.samples))
        if len(self.samples) == 1:
            w[0] = 1.0
            return w
        for tri in self.triangles:
            b = barycentric(self.unit[tri], p)
            if b.min() >= -EPS:
                w[tri] = np.clip(b, 0.0, None) / np.clip(b, 0.0, None).sum()
                return _clean(w)
        i, j, f = nearest_edge(self.unit, self.edges, p)
        w[i], w[j] = 1.0 - f, f
        return _clean(w)

    def containing(self, x: float, y: float) -> int | None:
        """Index of the triangle holding the input, or None outside the hull (the pad draws it)."""
        p = np.array([self.axes[0].normalise(self.axes[0].clamp(x)), self.axes[1].normalise(self.axes[1].clamp(y))])
        for k, tri in enumerate(self.triangles):
            if barycentric(self.unit[tri], p).min() >= -EPS:
                return k
        return None


class DirectionalBlendSpace:
    """Unity's "2D freeform directional" (gradient band interpolation in polar space, Johansen 2009):
    samples are velocities (a direction and a speed, the still pose at the origin). Each sample's
    influence is the least, over the other samples, of 1 - the input's projection along the band
    between the two, measured in (relative speed, angle x ANGLE_WEIGHT); normalised to sum 1.
    Two samples at one speed split by angle, one sample and the origin by speed; no triangles."""

    ANGLE_WEIGHT = 2.0  # radians count double against relative speed (Unity's and Johansen's choice)

    def __init__(self, samples: list[Sample], axes: tuple[Axis, Axis] | None = None):
        if not samples:
            raise ValueError("a blend space needs at least one sample")
        self.samples = list(samples)
        self.points = np.array([[float(s.position[0]), float(s.position[1])] for s in samples])
        self.axes = axes if axes is not None else (Axis(-1.0, 1.0), Axis(-1.0, 1.0))
        d = np.linalg.norm(self.points[:, None] - self.points[None], axis=-1) + np.eye(len(samples))
        if len(samples) > 1 and d.min() <= EPS:
            raise ValueError("two blend-space samples at the same point")
        self.triangles = np.zeros((0, 3), np.int64)
        self.edges: list[tuple[int, int]] = []

    def weights(self, x: float, y: float) -> np.ndarray:
        p = np.array([self.axes[0].clamp(x), self.axes[1].clamp(y)])
        pts = self.points
        n = len(pts)
        h = np.ones(n)
        r = np.linalg.norm(pts, axis=1)
        rp = float(np.linalg.norm(p))
        for i in range(n):
            for j in range(n):
                if i == j:
                    continue
                mean = 0.5 * (r[i] + r[j])
                a_ij = _angle(pts[i], pts[j]) if r[i] > EPS and r[j] > EPS else 0.0
                a_ip = _angle(pts[i], p) if r[i] > EPS and rp > EPS and r[j] > EPS else 0.0
                v_ij = np.array([(r[j] - r[i]) / mean, a_ij * self.ANGLE_WEIGHT])
                v_ip = np.array([(rp - r[i]) / mean, a_ip * self.ANGLE_WEIGHT])
                h[i] = min(h[i], 1.0 - float(v_ip @ v_ij) / float(v_ij @ v_ij))
        h = np.clip(h, 0.0, None)
        total = h.sum()
        if total <= EPS:  # beyond every band: the nearest sample
            h = np.zeros(n)
            h[int(np.argmin(np.linalg.norm(pts - p, axis=1)))] = 1.0
            return h
        return _clean(h / total)

    def containing(self, _x: float, _y: float) -> int | None:
        return None  # no triangles: the pad draws bands' samples only


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    """The signed angle from direction a to direction b, in (-pi, pi]."""
    return float(np.arctan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1]))


def _clean(w: np.ndarray) -> np.ndarray:
    """Weights within EPS of 0 or 1 made exact, so a sample's own point poses exactly its clip."""
    w = np.where(np.abs(w) < EPS, 0.0, w)
    big = np.flatnonzero(np.abs(w - 1.0) < EPS)
    if len(big):
        w[:] = 0.0
        w[big[0]] = 1.0
    return w


def barycentric(tri: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(3,) barycentric coordinates of p in the triangle (3, 2)."""
    a, b, c = tri
    m = np.array([[b[0] - a[0], c[0] - a[0]], [b[1] - a[1], c[1] - a[1]]])
    det = m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
    if abs(det) <= EPS * EPS:
        return np.array([-1.0, -1.0, -1.0])
    d = p - a
    v = (d[0] * m[1, 1] - d[1] * m[0, 1]) / det
    w = (m[0, 0] * d[1] - m[1, 0] * d[0]) / det
    return np.array([1.0 - v - w, v, w])


def nearest_edge(points: np.ndarray, edges: list[tuple[int, int]], p: np.ndarray) -> tuple[int, int, float]:
    """The edge (i, j) nearest p and where on it (0 at i, 1 at j) the nearest point lies."""
    best = None
    for i, j in edges:
        a, b = points[i], points[j]
        ab = b - a
        f = float(np.clip(np.dot(p - a, ab) / max(float(np.dot(ab, ab)), EPS), 0.0, 1.0))
        d = float(np.linalg.norm(a + f * ab - p))
        if best is None or d < best[0] - EPS:
            best = (d, i, j, f)
    return best[1], best[2], best[3]


def _circumcircle(pts: np.ndarray, tri: tuple[int, int, int]) -> tuple[np.ndarray, float]:
    a, b, c = pts[list(tri)]
    d = 2.0 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    if abs(d) <= 1e-18:
        return np.array([np.inf, np.inf]), np.inf
    sa, sb, sc = a @ a, b @ b, c @ c
    ux = (sa * (b[1] - c[1]) + sb * (c[1] - a[1]) + sc * (a[1] - b[1])) / d
    uy = (sa * (c[0] - b[0]) + sb * (a[0] - c[0]) + sc * (b[0] - a[0])) / d
    centre = np.array([ux, uy])
    return centre, float(np.sum((a - centre) ** 2))


def delaunay(points: np.ndarray) -> np.ndarray:
    """(T, 3) triangles (counter-clockwise) of the Delaunay triangulation of (P, 2) points, by
    Bowyer-Watson: each point in turn removes the triangles whose circumcircle holds it and fans the
    hole's boundary to it. Collinear points give no triangles (T = 0)."""
    n = len(points)
    if n < 3:
        return np.zeros((0, 3), np.int64)
    lo, hi = points.min(axis=0), points.max(axis=0)
    size = max(float((hi - lo).max()), 1.0)
    mid = 0.5 * (lo + hi)
    big = np.array([mid + [-20 * size, -10 * size], mid + [20 * size, -10 * size], mid + [0.0, 20 * size]])
    pts = np.concatenate([points, big])
    tris = {(n, n + 1, n + 2): _circumcircle(pts, (n, n + 1, n + 2))}
    for i in range(n):
        p = pts[i]
        bad = [t for t, (c, r2) in tris.items() if np.sum((p - c) ** 2) < r2 * (1 + 1e-12)]
        boundary: dict = {}  # undirected edge -> (how many bad triangles share it, one direction)
        for t in bad:
            for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
                key = (min(e), max(e))
                boundary[key] = (boundary.get(key, (0, e))[0] + 1, e)
            del tris[t]
        for k, (a, b) in boundary.values():
            if k == 1:
                tris[(a, b, i)] = _circumcircle(pts, (a, b, i))
    out = [t for t in tris if max(t) < n]
    out = [_ccw(points, t) for t in out if abs(_area(points, t)) > 1e-12]
    return np.array(sorted(out), np.int64).reshape(-1, 3)


def _area(pts, t) -> float:
    a, b, c = pts[list(t)]
    return 0.5 * float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


def _ccw(pts, t):
    return tuple(t) if _area(pts, t) > 0 else (t[0], t[2], t[1])


def hull_edges(triangles: np.ndarray) -> list[tuple[int, int]]:
    """The edges that belong to one triangle only: the triangulation's outline."""
    count: dict = {}
    for t in triangles:
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            key = (min(a, b), max(a, b))
            count[key] = count.get(key, 0) + 1
    return sorted(int_pair for int_pair, k in count.items() if k == 1)


def _chain(points: np.ndarray) -> list[tuple[int, int]]:
    """Collinear points (no triangles): the segments between neighbours along their line."""
    if len(points) < 2:
        return []
    d = points - points.mean(axis=0)
    axis = np.linalg.svd(d, full_matrices=False)[2][0]
    order = np.argsort(d @ axis)
    return [(int(order[k]), int(order[k + 1])) for k in range(len(order) - 1)]
