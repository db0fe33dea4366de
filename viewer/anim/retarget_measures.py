"""Measures of a retarget (for ``viewer retarget-report``): limb-direction agreement, foot skate and
the floor (the lowest point over the clip, as a share of the height, against the source's).

Pure numpy over frames (F, J, 4, 4). A limb direction is the world vector from a humanoid joint
to the next one down its chain (upper arm -> forearm -> hand, thigh -> shin -> foot, hips -> spine
-> chest -> neck -> head); source directions are turned by the facing yaw first.
"""

from __future__ import annotations

import numpy as np

from .bounds import posed_extents

CHUNK = 50  # poses skinned at once: (CHUNK, V, 4, 4, 4) blend matrices stay small

LIMBS = [(f"{s}_{a}", f"{s}_{b}") for s in ("left", "right")
         for a, b in (("upperarm", "lowerarm"), ("lowerarm", "hand"), ("upperleg", "lowerleg"), ("lowerleg", "foot"))]
LIMBS += [("hips", "chest"), ("chest", "head")]


def limb_angles(src_world: np.ndarray, tgt_world: np.ndarray, source_joints: dict, target_joints: dict,
                facing: np.ndarray) -> dict[str, float]:
    """Mean angle in degrees between each limb's source and target world direction, over frames."""
    out = {}
    for a, b in LIMBS:
        if not all(k in source_joints and k in target_joints for k in (a, b)):
            continue
        ds = (src_world[:, source_joints[b], :3, 3] - src_world[:, source_joints[a], :3, 3]) @ facing.T
        dt = tgt_world[:, target_joints[b], :3, 3] - tgt_world[:, target_joints[a], :3, 3]
        cos = np.sum(ds * dt, -1) / np.maximum(np.linalg.norm(ds, axis=-1) * np.linalg.norm(dt, axis=-1), 1e-12)
        out[f"{a}->{b}"] = float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))).mean())
    return out


def horizontal_speed(points: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(F,) horizontal speed of points (F, 3) in units per second (central differences)."""
    vel = np.gradient(points[:, [0, 2]], axis=0) / np.maximum(np.gradient(times), 1e-9)[:, None]
    return np.linalg.norm(vel, axis=-1)


def foot_skate(points: np.ndarray, times: np.ndarray, contact: np.ndarray, unit_cm: float = 100.0) -> float:
    """Mean horizontal speed (cm/s) of a foot over its contact frames (0 with no contact)."""
    if not contact.any():
        return 0.0
    return float(horizontal_speed(points, times)[contact].mean() * unit_cm)


def lowest_and_height(model, clip, times) -> tuple[float, float, str]:
    """The lowest drawn point of ``model`` over ``clip`` at ``times``, its rest pose's height and what
    was measured: "vertices" (morphed, skinned), or "joints" for a bare skeleton (a BVH)."""
    lo = min(float(posed_extents(model, clip, times[k:k + CHUNK], points=4000)[0][:, 1].min())
             for k in range(0, len(times), CHUNK))
    rest_lo, rest_hi = posed_extents(model, None, [0.0], points=4000)
    drawn = any(m.in_scene and m.primitives for m in model.meshes)  # as posed_extents decides
    return lo, float(rest_hi[0, 1] - rest_lo[0, 1]), "vertices" if drawn else "joints"


def floor_offset(source: tuple[float, float, str], target: tuple[float, float, str]) -> dict:
    """Source and target (``lowest_and_height`` each): their lowest points as shares of their heights,
    and how far the target's lies from the source's share (above: +), as a share and in metres."""
    (s_lo, s_h, s_kind), (t_lo, t_h, t_kind) = source, target
    s_share, t_share = s_lo / max(s_h, 1e-9), t_lo / max(t_h, 1e-9)
    return {"source_lowest_m": s_lo, "source_height_m": s_h, "source_points": s_kind, "source_share": s_share,
            "target_lowest_m": t_lo, "target_height_m": t_h, "target_points": t_kind, "target_share": t_share,
            "offset_share": t_share - s_share, "offset_m": (t_share - s_share) * t_h}
