"""glTF morph targets: each primitive's POSITION / NORMAL / TANGENT deltas, each mesh's target names
(``extras.targetNames``) and default weights (the node's ``weights`` override the mesh's)."""

from __future__ import annotations

import numpy as np

from ..anim.morph import MorphTargets
from .reader_common import f32

KINDS = ("POSITION", "NORMAL", "TANGENT")


def read_targets(ctx, prim, what: str, v: int) -> MorphTargets | None:
    """The primitive's targets as (T, V, 3) deltas; None without targets."""
    targets = prim.targets or []
    if not targets:
        return None
    if not isinstance(targets, list):
        ctx.fail(f"{what} targets is not a list")
    # Before stacking: any number of targets may name one accessor (decoded once), so the
    # (T, V, 3) arrays are charged to the load's budget as what they will allocate.
    kinds = sum(1 for kind in KINDS if any(hasattr(t, "get") and t.get(kind) is not None for t in targets))
    ctx.budget.charge(len(targets) * v * 3 * 4 * max(kinds, 1), f"{what} morph targets")
    parts: dict[str, list] = {k: [] for k in KINDS}
    for ti, target in enumerate(targets):
        for kind in KINDS:
            index = target.get(kind)
            if index is None:
                parts[kind].append(None)
                continue
            a = ctx.acc.read(index, as_float=True, what=f"{what} target {ti} {kind}")
            if a.shape != (v, 3):
                ctx.fail(f"{what} target {ti} {kind}: accessor {index} has shape {a.shape}, expected ({v}, 3)")
            parts[kind].append(a)
    if all(p is None for p in parts["POSITION"]) and all(p is None for p in parts["NORMAL"]):
        ctx.warn_once(f"empty-targets:{what}", f"{what} has morph targets without POSITION or NORMAL deltas")
    out = {k: _stacked(parts[k], v) for k in KINDS}
    positions = out["POSITION"] if out["POSITION"] is not None else f32(np.zeros((len(targets), v, 3)))
    return MorphTargets(positions=positions, normals=out["NORMAL"], tangents=out["TANGENT"])


def _stacked(deltas: list, v: int):
    """(T, V, 3) float32, zeros for the targets that lack this kind; None when none has it."""
    if all(d is None for d in deltas):
        return None
    return f32(np.stack([np.zeros((v, 3)) if d is None else d for d in deltas]))


def target_count(ctx, mesh_index: int, prims) -> int:
    """The mesh's target count: the same for every primitive (the spec), or one error line."""
    counts = sorted({0 if p.targets is None else p.targets.count for p in prims})
    if len(counts) > 1:
        ctx.fail(f"mesh {mesh_index} primitives have different morph target counts "
                 f"({', '.join(map(str, counts))})")
    return counts[0] if counts else 0


def target_names(ctx, mesh_index: int, mesh, count: int) -> tuple[str, ...]:
    """``extras.targetNames`` when it names every target (extras may hold anything), else 'target i'."""
    extras = mesh.extras
    names = extras.get("targetNames") if hasattr(extras, "get") else None
    fallback = tuple(f"target {i}" for i in range(count))
    if names is None:
        return fallback
    if not isinstance(names, list) or len(names) != count or not all(isinstance(n, str) for n in names):
        ctx.warnings.append(f"mesh {mesh_index} extras.targetNames does not name its {count} targets; "
                            "numbered instead")
        return fallback
    return tuple(names)


def default_weights(ctx, node_index: int, node, mesh_index: int, mesh, count: int) -> np.ndarray:
    """The node's weights, else the mesh's, else zeros; a list of the wrong length is warned and padded."""
    for owner, values in ((f"node {node_index}", node.weights), (f"mesh {mesh_index}", mesh.weights)):
        if values is None:
            continue
        w = np.asarray(values, np.float64).reshape(-1)
        if not np.all(np.isfinite(w)):
            ctx.fail(f"{owner} weights contain NaN or infinite values")
        if len(w) != count:
            ctx.warn_once(f"weights:{owner}", f"{owner} has {len(w)} morph weights for {count} targets; "
                                              "the missing ones are 0")
            w = np.concatenate([w, np.zeros(max(count - len(w), 0))])[:count]
        return w
    return np.zeros(count)
