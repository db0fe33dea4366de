"""Mesh geometry and skins: flat, read-only arrays ready for the CPU reference and the GPU."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .morph import MorphTargets


@dataclass(frozen=True)
class Primitive:
    positions: np.ndarray  # (V, 3) float32, in the mesh node's space (bind space when skinned)
    normals: np.ndarray  # (V, 3) float32, unit
    indices: np.ndarray  # (I,) uint32, triangle list
    texcoords: np.ndarray | None = None  # (V, 2) float32
    colors: np.ndarray | None = None  # (V, 4) float32 linear RGBA
    joints: np.ndarray | None = None  # (V, 4) or (V, 8) uint16 indices into the skin's joints
    weights: np.ndarray | None = None  # (V, 4) or (V, 8) float32, sum 1, largest first
    material: int | None = None
    targets: MorphTargets | None = None  # morph target deltas, applied before skinning
    tangents: np.ndarray | None = None  # (V, 4) float32: unit xyz and handedness w = +-1 (the file's)

    @property
    def vertex_count(self) -> int:
        return len(self.positions)

    @property
    def skinned(self) -> bool:
        return self.joints is not None

    @property
    def influences(self) -> int:
        """Skin influences per vertex: 4, or 8 where the file needs more (0 unskinned)."""
        return 0 if self.joints is None else self.joints.shape[1]


@dataclass(frozen=True)
class Skin:
    name: str
    joints: np.ndarray  # (K,) int32 skeleton joint indices, in the file's skin order
    inverse_bind: np.ndarray  # (K, 4, 4) float64


@dataclass(frozen=True)
class SkinnedMesh:
    """A mesh drawn by one node: skinned through ``skin`` or rigidly by the node's world matrix.

    For a skinned mesh the node's own transform is ignored, as glTF requires.
    """

    name: str
    node: int  # skeleton joint index of the node that draws it
    primitives: tuple[Primitive, ...]
    skin: int | None = None
    in_scene: bool = True
    source_node: int = 0  # the node's index in the file
    target_names: tuple[str, ...] = ()  # morph targets (extras.targetNames, else "target i")

    @property
    def target_count(self) -> int:
        return len(self.target_names)

    @property
    def vertex_count(self) -> int:
        return sum(p.vertex_count for p in self.primitives)
