"""The runtime model every reader produces: skeleton, skins, meshes, materials and clips."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .anim.clip import Clip
from .anim.mesh import Skin, SkinnedMesh
from .anim.skeleton import Skeleton


@dataclass(frozen=True)
class Material:
    """glTF 2.0's metallic-roughness material (the defaults are the spec's).

    Images are (H, W, 4) uint8 RGBA, first row at the top, shared between materials that
    use the same file image. Base colour and emissive images are sRGB; metallic-roughness
    (roughness in G, metallic in B), normal and occlusion (R) images are linear.
    """

    name: str = ""
    base_color_factor: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    base_color_texture: np.ndarray | None = None
    metallic_factor: float = 1.0
    roughness_factor: float = 1.0
    metallic_roughness_texture: np.ndarray | None = None
    normal_texture: np.ndarray | None = None
    normal_scale: float = 1.0
    occlusion_texture: np.ndarray | None = None
    occlusion_strength: float = 1.0
    emissive_factor: tuple[float, float, float] = (0.0, 0.0, 0.0)
    emissive_texture: np.ndarray | None = None
    emissive_strength: float = 1.0  # KHR_materials_emissive_strength
    alpha_mode: str = "OPAQUE"  # "OPAQUE" | "MASK" | "BLEND"
    alpha_cutoff: float = 0.5
    double_sided: bool = False
    unlit: bool = False  # KHR_materials_unlit: the base colour as it is, no lighting


@dataclass
class Model:
    path: Path
    format: str  # "gltf", "glb", "x"
    skeleton: Skeleton
    skins: list[Skin]
    meshes: list[SkinnedMesh]
    materials: list[Material]
    clips: list[Clip]
    warnings: list[str] = field(default_factory=list)
    # Facts about the source file for `viewer info` (scenes, node count, influence stats...).
    source: dict = field(default_factory=dict)

    def clip_index(self, key: str | int | None) -> int | None:
        """Resolve ``--clip`` (name, index or 'none'); None means the rest pose."""
        if key is None or key == "none":
            return None
        if isinstance(key, int) or (isinstance(key, str) and key.lstrip("-").isdigit()):
            i = int(key)
            if not 0 <= i < len(self.clips):
                raise KeyError(f"clip index {i} out of range (the model has {len(self.clips)} clips)")
            return i
        for i, c in enumerate(self.clips):
            if c.name == key:
                return i
        names = ", ".join(repr(c.name) for c in self.clips) or "none"
        raise KeyError(f"no clip named {key!r} (clips: {names})")

    def morph_slot(self, mesh: str, target: str) -> int:
        """The flat weight slot (skeleton.morph) of a mesh's target, by names (or the target's index)."""
        found = [m for m in self.meshes if m.name == mesh and m.target_count]
        if not found:
            names = ", ".join(repr(m.name) for m in self.meshes if m.target_count) or "none"
            raise KeyError(f"no mesh named {mesh!r} with morph targets (meshes with targets: {names})")
        m = found[0]
        if target in m.target_names:
            i = m.target_names.index(target)
        elif target.isdigit() and int(target) < m.target_count:
            i = int(target)
        else:
            raise KeyError(f"mesh {mesh!r} has no morph target {target!r} (targets: "
                           f"{', '.join(map(repr, m.target_names))})")
        return self.skeleton.morph.slots(m.node).start + i

    def clip(self, key: str | int | None) -> Clip | None:
        i = self.clip_index(key)
        return None if i is None else self.clips[i]
