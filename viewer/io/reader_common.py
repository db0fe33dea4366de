"""Helpers every reader shares: read-only arrays, unique names, influence statistics."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from . import geometry


def read_only(a, dtype=None) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=dtype)
    a.setflags(write=False)
    return a


def f32(a) -> np.ndarray:
    return read_only(np.asarray(a, np.float32))


def first_far_matrix(mats) -> int | None:
    """Which of the matrices (N, 4, 4) first holds an entry that is NaN, infinite or beyond
    MAX_EXTENT, or None. Readers check before they decompose: its norms overflow (a numpy
    RuntimeWarning) from 1e154 up, and the runtime's contract would refuse such a model anyway."""
    from .model_checks import MAX_EXTENT

    far = ~np.all(np.abs(np.asarray(mats, np.float64)) <= MAX_EXTENT, axis=(-2, -1))
    hits = np.flatnonzero(far)
    return int(hits[0]) if len(hits) else None


def unique_names(names: Iterable[str]) -> list[str]:
    """Names made unique by suffixing ``.2``, ``.3``...; linear however many repeat.

    A counter per base name only grows, so each clash costs amortised O(1) probes even for
    20,000 copies of one name or adversarial names like 'a.2' beside 'a'.
    """
    taken: set[str] = set()
    next_suffix: dict[str, int] = {}
    out = []
    for name in names:
        unique = name
        if unique in taken:
            k = next_suffix.get(name, 2)
            while f"{name}.{k}" in taken:
                k += 1
            unique = f"{name}.{k}"
            next_suffix[name] = k + 1
        taken.add(unique)
        out.append(unique)
    return out


MAX_INFLUENCES = 8  # what the shader and the CPU reference skin exactly (JOINTS_0 / JOINTS_1)


class InfluenceStats:
    """Per-model counts of how skin influences were reduced to four or eight, and the warnings they give."""

    def __init__(self, unweighted_binding: str = "their skin's first joint"):
        self.unweighted_binding = unweighted_binding
        self.max_influences = 0
        self.reduced_vertices = 0
        self.renormalized_vertices = 0
        self.unweighted_vertices = 0

    def reduce(self, joints: np.ndarray, weights: np.ndarray, counted: np.ndarray | None = None):
        """(V, N) influences -> four per vertex, or eight where some vertex has more than four (the
        common case keeps the cheaper layout); beyond eight the largest, renormalised, counted.

        ``counted`` selects the rows that count in the statistics (default: all).
        """
        nonzero_all = (weights > 0).sum(axis=1)
        nonzero = nonzero_all if counted is None else nonzero_all[counted]
        self.max_influences = max(self.max_influences, int(nonzero.max(initial=0)))
        self.reduced_vertices += int((nonzero > MAX_INFLUENCES).sum())
        k = 4 if int(nonzero_all.max(initial=0)) <= 4 else MAX_INFLUENCES
        j, w, fixed, empty = geometry.top_k_normalized(joints, weights, k)
        self.renormalized_vertices += fixed
        self.unweighted_vertices += empty
        return j, w

    def as_dict(self) -> dict:
        return {"max_influences": self.max_influences, "reduced_vertices": self.reduced_vertices,
                "renormalized_vertices": self.renormalized_vertices,
                "unweighted_vertices": self.unweighted_vertices}

    def warnings(self) -> list[str]:
        out = []
        if self.reduced_vertices:
            out.append(f"{self.reduced_vertices} vertices had more than {MAX_INFLUENCES} influences; kept the "
                       f"{MAX_INFLUENCES} largest, renormalised")
        if self.renormalized_vertices:
            out.append(f"{self.renormalized_vertices} vertices had weights not summing to 1; renormalised")
        if self.unweighted_vertices:
            out.append(f"{self.unweighted_vertices} skinned vertices had no weight; bound to "
                       f"{self.unweighted_binding}")
        return out
