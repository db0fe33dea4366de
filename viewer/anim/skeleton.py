"""The skeleton: a flat, read-only joint hierarchy in topological order.

Every transform node of a model is a joint here (glTF nodes, .x frames), so
node animation and skinning share one evaluation. ``parents[i] < i`` with -1
for roots, so local-to-world is one pass per depth level.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .morph import MorphLayout


def _frozen(a: np.ndarray, dtype) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Skeleton:
    """Every transform node of a model as one joint, parents before children, read-only.

    ``names`` are unique (the readers make them so); ``parents[i] < i`` (-1 for a root); the rest
    pose is TRS per joint (``rest_translation``, ``rest_rotation`` xyzw, ``rest_scale``), except the
    joints in ``fixed_local_index`` whose rest matrix has a shear TRS cannot hold: they keep
    ``fixed_local_matrix`` as their local matrix. ``levels`` groups joints by depth, so local-to-world
    is one vectorised step per level (anim/hierarchy.py). ``morph`` places each morphed node's
    weights in one flat vector (anim/morph.MorphLayout).
    """

    names: tuple[str, ...]
    parents: np.ndarray  # (J,) int32, parents[i] < i, -1 for roots
    rest_translation: np.ndarray  # (J, 3) float64
    rest_rotation: np.ndarray  # (J, 4) float64, xyzw, unit
    rest_scale: np.ndarray  # (J, 3) float64
    # Joints whose rest matrix has shear TRS cannot hold: (indices (K,), matrices (K,4,4)).
    fixed_local_index: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    fixed_local_matrix: np.ndarray = field(default_factory=lambda: np.zeros((0, 4, 4)))
    # Index of each joint's source node in its file (document order), for reporting.
    source_index: np.ndarray | None = None
    # Morph weights as node properties: each morphed node's slots in one flat vector.
    morph: MorphLayout | None = None
    levels: tuple[tuple[np.ndarray, np.ndarray], ...] = field(init=False, repr=False)

    def __post_init__(self):
        parents = np.asarray(self.parents, dtype=np.int32)
        j = len(parents)
        if len(self.names) != j:
            raise ValueError(f"skeleton: {len(self.names)} names for {j} joints")
        if np.any(parents >= np.arange(j)):
            raise ValueError("skeleton: joints are not in topological order (parents[i] < i)")
        if np.any(parents < -1):
            raise ValueError("skeleton: parent index below -1")
        for name, arr, width in (
            ("rest_translation", self.rest_translation, 3),
            ("rest_rotation", self.rest_rotation, 4),
            ("rest_scale", self.rest_scale, 3),
        ):
            if np.shape(arr) != (j, width):
                raise ValueError(f"skeleton: {name} has shape {np.shape(arr)}, expected ({j}, {width})")
        set_ = object.__setattr__
        set_(self, "parents", _frozen(parents, np.int32))
        set_(self, "rest_translation", _frozen(self.rest_translation, np.float64))
        set_(self, "rest_rotation", _frozen(self.rest_rotation, np.float64))
        set_(self, "rest_scale", _frozen(self.rest_scale, np.float64))
        set_(self, "fixed_local_index", _frozen(self.fixed_local_index, np.int32))
        set_(self, "fixed_local_matrix", _frozen(self.fixed_local_matrix, np.float64))
        src = np.arange(j) if self.source_index is None else self.source_index
        set_(self, "source_index", _frozen(src, np.int32))
        set_(self, "levels", _depth_levels(parents))
        if self.morph is None:
            set_(self, "morph", MorphLayout.empty(j))
        elif len(self.morph.start) != j:
            raise ValueError(f"skeleton: morph layout for {len(self.morph.start)} joints, expected {j}")

    @property
    def joint_count(self) -> int:
        return len(self.parents)

    def index(self, name: str) -> int:
        """Joint index by name (first match)."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"no joint named {name!r}") from None

    def depth(self) -> np.ndarray:
        d = np.zeros(self.joint_count, np.int32)
        for level, (idx, _) in enumerate(self.levels, start=1):
            d[idx] = level
        return d

    def subtree_mask(self, root: int) -> np.ndarray:
        """Boolean (J,) mask of root and all its descendants."""
        mask = np.zeros(self.joint_count, bool)
        mask[root] = True
        for i in range(root + 1, self.joint_count):  # topological order: one forward pass
            p = self.parents[i]
            if p >= 0 and mask[p]:
                mask[i] = True
        return mask


def _depth_levels(parents: np.ndarray) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    """(joint indices, their parents) for each depth >= 1, in order."""
    depth = np.zeros(len(parents), np.int32)
    for i, p in enumerate(parents):  # load-time only
        if p >= 0:
            depth[i] = depth[p] + 1
    levels = []
    for d in range(1, int(depth.max(initial=0)) + 1):
        idx = np.flatnonzero(depth == d).astype(np.int32)
        levels.append((_frozen(idx, np.int32), _frozen(parents[idx], np.int32)))
    return tuple(levels)
