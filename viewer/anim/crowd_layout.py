"""Where the characters of a crowd stand and how each one moves, seeded; and which ones a camera sees.

Every instance has its own place and heading (a grid, or scattered), clip, phase, playback
speed and shake (amplitude, phase and rate), all drawn from one seed so a crowd is the same
every run. Culling tests each instance's bounding sphere against the six frustum planes, all
instances at once, and returns the visible ones as a compact index list.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CrowdLayout:
    positions: np.ndarray  # (N, 3) on the ground plane (y = 0)
    yaw: np.ndarray  # (N,) radians about +Y
    clip: np.ndarray  # (N,) int: index into the crowd's clip list
    phase: np.ndarray  # (N,) seconds added to the crowd clock
    speed: np.ndarray  # (N,) playback speed
    shake_amplitude: np.ndarray  # (N,) factor on the shake's amplitude
    shake_phase: np.ndarray  # (N,) radians
    shake_rate: np.ndarray  # (N,) factor on the shake's speed

    @property
    def count(self) -> int:
        return len(self.yaw)

    @classmethod
    def seeded(cls, count: int, clips: int, spacing: float, seed: int = 0, scatter: bool = False,
               shake: bool = True) -> CrowdLayout:
        """``count`` characters ``spacing`` apart on a square-ish grid (or scattered over the same area)."""
        rng = np.random.default_rng(seed)
        cols = int(np.ceil(np.sqrt(count)))
        rows = int(np.ceil(count / cols))
        if scatter:
            xz = rng.uniform(0, 1, (count, 2)) * [cols, rows]
        else:
            k = np.arange(count)
            xz = np.stack([k % cols, k // cols], axis=1) + 0.5 + rng.uniform(-0.15, 0.15, (count, 2))
        xz = (xz - [cols / 2, rows / 2]) * spacing
        positions = np.stack([xz[:, 0], np.zeros(count), xz[:, 1]], axis=1)
        on = 1.0 if shake else 0.0
        return cls(positions=positions, yaw=rng.uniform(-0.6, 0.6, count),
                   clip=rng.integers(0, max(clips, 1), count), phase=rng.uniform(0, 10, count),
                   speed=rng.uniform(0.8, 1.25, count), shake_amplitude=on * rng.uniform(0.3, 1.2, count),
                   shake_phase=rng.uniform(0, 2 * np.pi, count), shake_rate=rng.uniform(0.7, 1.3, count))

    def matrices(self, index: np.ndarray | None = None) -> np.ndarray:
        """(M, 4, 4) instance-to-world matrices (a turn about +Y, then the position)."""
        idx = np.arange(self.count) if index is None else index
        c, s = np.cos(self.yaw[idx]), np.sin(self.yaw[idx])
        m = np.zeros((len(idx), 4, 4))
        m[:, 0, 0], m[:, 0, 2], m[:, 2, 0], m[:, 2, 2] = c, s, -s, c
        m[:, 1, 1] = m[:, 3, 3] = 1.0
        m[:, :3, 3] = self.positions[idx]
        return m


def sphere(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, float]:
    """The bounding sphere (centre, radius) of a box."""
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    return (lo + hi) / 2, float(np.linalg.norm(hi - lo)) / 2


def world_centers(layout: CrowdLayout, center: np.ndarray) -> np.ndarray:
    """(N, 3) each instance's bounding-sphere centre in world space."""
    c, s = np.cos(layout.yaw), np.sin(layout.yaw)
    x, y, z = center
    return layout.positions + np.stack([c * x + s * z, np.full_like(c, y), -s * x + c * z], axis=1)


def frustum_planes(view_proj: np.ndarray) -> np.ndarray:
    """(6, 4) planes (a, b, c, d), normals pointing inwards and unit length, of a column-vector
    view-projection matrix (Gribb and Hartmann: row 3 plus or minus rows 0, 1 and 2)."""
    m = np.asarray(view_proj, np.float64)
    planes = np.stack([m[3] + m[0], m[3] - m[0], m[3] + m[1], m[3] - m[1], m[3] + m[2], m[3] - m[2]])
    return planes / np.linalg.norm(planes[:, :3], axis=1, keepdims=True)


def cull(view_proj: np.ndarray, centers: np.ndarray, radius: float) -> np.ndarray:
    """Indices (ascending) of the spheres (centers (N, 3), one radius) not wholly outside the frustum."""
    planes = frustum_planes(view_proj)
    distance = centers @ planes[:, :3].T + planes[:, 3]  # (N, 6)
    return np.flatnonzero(np.all(distance >= -radius, axis=1))
