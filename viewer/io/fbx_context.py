"""What the FBX builders share while the worker's arrays become a model: the arrays and their
checks, the node -> joint map, the load's budget, the influence statistics and the warnings."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ModelError
from .budget import Budget
from .fbx_protocol import name
from .reader_common import InfluenceStats


class FbxContext:
    def __init__(self, path: Path, meta: dict, arrays: dict, budget: Budget):
        self.path, self.meta, self.arrays, self.budget = path, meta, arrays, budget
        self.warnings: list[str] = list(dict.fromkeys(meta.get("warnings", [])))
        self.stats = InfluenceStats(unweighted_binding="their mesh's node")
        self.joint_of = np.zeros(0, np.int64)  # FBX node -> skeleton joint (-1: not a joint); fbx_nodes sets it

    def fail(self, problem: str):
        raise ModelError(self.path, problem)

    def has(self, kind: str, *index: int) -> bool:
        return name(kind, *index) in self.arrays

    def array(self, kind: str, *index: int, finite: bool = False) -> np.ndarray:
        """The worker's array (its shape already checked by fbx_protocol.decode); ``finite``: as float64,
        refused when it holds NaN or infinities."""
        key = name(kind, *index)
        a = self.arrays.get(key)
        if a is None:
            self.fail(f"the FBX parser returned no {key}")
        if finite:
            a = a.astype(np.float64)
            if not np.all(np.isfinite(a)):
                self.fail(f"{_what(kind)} holds NaN or infinite values")
        return a

    def joint(self, node: int, what: str) -> int:
        """The joint of FBX node ``node``, for a mesh, a bone or an animation."""
        if not 0 <= node < len(self.joint_of) or self.joint_of[node] < 0:
            self.fail(f"{what} refers to node {node}, which is not in the hierarchy")
        return int(self.joint_of[node])


def _what(kind: str) -> str:
    return {"node_t": "a node translation", "node_r": "a node rotation", "node_s": "a node scale"}.get(
        kind, f"FBX data {kind}")
