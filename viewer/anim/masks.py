"""Per-joint layer masks from subtree roots: "Spine" or "Spine:1,LeftArm:0.5"."""

from __future__ import annotations

import numpy as np

from .skeleton import Skeleton


def resolve_joint(skeleton: Skeleton, name: str) -> int:
    """A joint by exact name, else the one case-insensitive match; KeyError listing the names."""
    if name in skeleton.names:
        return skeleton.names.index(name)
    folded = [i for i, n in enumerate(skeleton.names) if n.lower() == name.lower()]
    if len(folded) == 1:
        return folded[0]
    sample = ", ".join(skeleton.names[:12]) + (" ..." if skeleton.joint_count > 12 else "")
    raise KeyError(f"no joint named {name!r} (joints: {sample})")


def parse_mask_spec(spec: str) -> list[tuple[str, float]]:
    out = []
    for part in spec.split(","):
        part = part.strip()
        if not part:
            continue
        name, _, w = part.rpartition(":") if ":" in part else (part, "", "1")
        try:
            out.append((name.strip(), float(w)))
        except ValueError:
            out.append((part, 1.0))  # a colon inside a joint name (mixamorig:Hips)
    return out


def joint_mask(skeleton: Skeleton, roots: list[tuple[str, float]] | str) -> np.ndarray:
    """(J,) weights: each root's subtree gets its weight; deeper roots override shallower ones."""
    if isinstance(roots, str):
        roots = parse_mask_spec(roots)
    depth = skeleton.depth()
    resolved = sorted(((resolve_joint(skeleton, n), w) for n, w in roots), key=lambda jw: depth[jw[0]])
    mask = np.zeros(skeleton.joint_count)
    for j, w in resolved:
        mask[skeleton.subtree_mask(j)] = w
    return mask
