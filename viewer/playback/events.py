"""Scripted "physics" events that trigger shakes: a board riding over rough snow.

The terrain is a seeded random height profile; the rider moves over it at a
steady speed and every bump whose vertical acceleration passes a threshold
triggers an arm-shake (the hardest ones a hit-react) with a strength that
follows the jolt.
"""

from __future__ import annotations

import numpy as np

from .state import Trigger


def rough_terrain_triggers(seed: int = 0, duration: float = 20.0, speed: float = 8.0,
                           roughness: float = 0.05, threshold: float = 7.0) -> list[Trigger]:
    rng = np.random.default_rng(seed)
    dt = 1.0 / 120.0
    t = np.arange(0.0, duration, dt)
    x = t * speed
    # terrain: a few random moguls (sums of bumps) plus fine chatter
    height = np.zeros_like(x)
    for _ in range(int(duration * speed / 6) + 1):
        centre, width = rng.uniform(0, x[-1] + 1), rng.uniform(0.6, 2.5)
        height += rng.uniform(0.3, 1.0) * roughness * 4 * np.exp(-((x - centre) / width) ** 2)
    height += 0.2 * roughness * np.convolve(rng.normal(size=len(x)), np.hanning(48) / 24, mode="same")
    accel = np.gradient(np.gradient(height, dt), dt)
    accel[:48] = accel[-48:] = 0.0  # the ends of the filtered profile are not terrain
    triggers = []
    last = -1.0
    for i in np.flatnonzero(np.abs(accel) > threshold):
        if t[i] - last < 0.35:  # one trigger per jolt
            continue
        last = t[i]
        jolt = min(abs(accel[i]) / threshold, 3.0)
        preset = "hit-react" if jolt > 2.5 else "arm-shake"
        triggers.append(Trigger(preset, round(float(t[i]), 4), strength=round(float(0.4 + 0.3 * jolt), 3),
                                duration=round(float(0.5 + 0.2 * jolt), 3)))
    return triggers
