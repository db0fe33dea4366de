"""An orbit camera around a target, framing a bounding box.

pyrr builds the projection and look-at matrices; they cross into this
project's column-vector convention through anim.transform.from_pyrr.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pyrr

from ..anim.transform import from_pyrr


@dataclass
class OrbitCamera:
    target: np.ndarray = field(default_factory=lambda: np.zeros(3))
    yaw: float = 25.0  # degrees about +Y; 0 looks at the model's front (+Z side)
    pitch: float = 12.0  # degrees above the horizon
    distance: float = 3.0
    fov_y: float = 35.0
    near: float = 0.01
    far: float = 100.0

    def eye(self) -> np.ndarray:
        yaw, pitch = np.radians(self.yaw), np.radians(self.pitch)
        d = np.array([np.cos(pitch) * np.sin(yaw), np.sin(pitch), np.cos(pitch) * np.cos(yaw)])
        return self.target + self.distance * d

    def view(self) -> np.ndarray:
        up = np.array([0.0, 1.0, 0.0])
        return from_pyrr(pyrr.matrix44.create_look_at(self.eye(), self.target, up))

    def projection(self, aspect: float) -> np.ndarray:
        return from_pyrr(pyrr.matrix44.create_perspective_projection(
            self.fov_y, aspect, self.near, self.far))

    def view_projection(self, aspect: float) -> np.ndarray:
        return self.projection(aspect) @ self.view()

    def frame(self, lo: np.ndarray, hi: np.ndarray, aspect: float = 16 / 9, margin: float = 1.12):
        """Aim at the box centre from far enough that its bounding sphere fits the view."""
        self.target = (np.asarray(lo) + np.asarray(hi)) / 2
        radius = max(float(np.linalg.norm(np.asarray(hi) - np.asarray(lo))) / 2, 1e-3)
        half = np.radians(self.fov_y) / 2
        half_fit = min(half, np.arctan(np.tan(half) * aspect))
        self.distance = margin * radius / np.sin(half_fit)
        self.near = max(self.distance - radius * 4, self.distance * 0.01)
        self.far = self.distance + radius * 8
        return self
