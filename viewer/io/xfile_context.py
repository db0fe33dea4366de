"""What the .x builders share while one file becomes a model: the object tree, the frames read so far,
the materials, the load's budget, warnings, and the checks that turn numbers into counts and indices."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ModelError
from ..model import Material
from .budget import Budget
from .reader_common import InfluenceStats


class XContext:
    def __init__(self, path: Path, roots: list, info: dict, budget: Budget):
        self.path, self.info, self.budget = path, info, budget
        self.roots = [r for r in roots if r.type != "template"]
        self.named = {r.name: r for r in self.roots if r.name}
        self.ticks = 4800.0
        self.names: list[str] = []
        self.parents: list[int] = []
        self.locals: list[np.ndarray] = []
        self.mesh_objects: list = []  # (node, Mesh object)
        self.stats = InfluenceStats(unweighted_binding="their mesh's frame")
        self.materials: list[Material] = []
        self.material_index: dict[int, int] = {}
        self.textures: dict[Path, np.ndarray | None] = {}
        self.warnings: list[str] = []
        self._warned: set[str] = set()

    def fail(self, problem: str):
        raise ModelError(self.path, problem)

    def warn_once(self, key: str, text: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            self.warnings.append(text)

    def indices(self, values: np.ndarray, upper: int, what: str) -> np.ndarray:
        """Numbers used as indices: whole and in [0, upper), checked before the cast to integers."""
        values = np.asarray(values)
        bad = (values < 0) | (values >= upper) | (values != np.floor(values))
        if bad.any():
            self.fail(f"{what} {values[bad][0]:g} is out of range (0 to {upper - 1})")
        return values.astype(np.int64)

    def count(self, value, what: str, limit: int) -> int:
        if not np.isfinite(value) or value != int(value) or value < 0:
            self.fail(f"{what} is {value!r}, not a count")
        if value > limit:
            self.fail(f"{what} is {int(value)}, but the object holds only {limit} more numbers")
        return int(value)
