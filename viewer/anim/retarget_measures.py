"""Measures of a retarget (for ``viewer retarget-report``): limb-direction agreement and foot skate.

Pure numpy over frames (F, J, 4, 4). A limb direction is the world vector from a humanoid joint
to the next one down its chain (upper arm -> forearm -> hand, thigh -> shin -> foot, hips -> spine
-> chest -> neck -> head); source directions are turned by the facing yaw first.
"""

from __future__ import annotations

import numpy as np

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
