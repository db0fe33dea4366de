"""What the glTF builders share while one document becomes a model: the document, its accessors, the
load's budget, the node-to-joint map, warnings, and the decode caches."""

from __future__ import annotations

import numpy as np

from ..errors import ModelError
from .budget import Budget
from .gltf_accessors import AccessorReader
from .gltf_document import Document
from .reader_common import InfluenceStats


class GltfContext:
    def __init__(self, doc: Document, budget: Budget):
        self.doc = doc
        self.g = doc.gltf
        self.path = doc.path
        self.budget = budget
        self.acc = AccessorReader(doc, budget)
        self.nodes = self.g.nodes or []
        self.order = np.zeros(0, np.int64)  # skeleton position -> document node index
        self.joint_of = np.zeros(len(self.nodes), np.int32)  # document node index -> skeleton position
        self.influence_stats = InfluenceStats()
        self.warnings: list[str] = []
        self._warned: set[str] = set()
        self.images: dict[int, np.ndarray | None] = {}
        self.mesh_primitives: dict[tuple, list] = {}
        self.draco: dict[int, tuple] = {}  # bufferView -> (faces, {unique id: attribute}) decoded

    def fail(self, problem: str):
        raise ModelError(self.path, problem)

    def warn_once(self, key: str, text: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            self.warnings.append(text)

    def vector(self, values, length: int, what: str) -> np.ndarray:
        try:
            v = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError):
            self.fail(f"{what} is not a list of numbers")
        if v.shape != (length,):
            self.fail(f"{what} has {v.size} numbers, expected {length}")
        if not np.all(np.isfinite(v)):
            self.fail(f"{what} contains NaN or infinite values")
        return v

    def buffer_view_bytes(self, view_index, what: str) -> bytes:
        buf, offset, length, _ = self.acc._view(what, view_index)
        return buf[offset:offset + length]
