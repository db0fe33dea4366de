"""Screen-space overlays drawn with ImGui: joint names under the mouse, the selected joint,
the compare labels."""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui


def project(view_proj: np.ndarray, points: np.ndarray, viewport) -> np.ndarray:
    """World points (N, 3) to window pixels (N, 2) in a viewport (x, y, w, h); NaN behind the eye."""
    p = np.c_[points, np.ones(len(points))] @ view_proj.T
    w = p[:, 3:4]
    ndc = np.where(w > 1e-9, p[:, :3] / np.where(w > 1e-9, w, 1.0), np.nan)
    x0, y0, vw, vh = viewport
    return np.c_[x0 + (ndc[:, 0] * 0.5 + 0.5) * vw, y0 + (0.5 - ndc[:, 1] * 0.5) * vh]


def joint_hover(names, world: np.ndarray, joints: np.ndarray, view_proj, viewport, radius: float = 10.0):
    """Dot every joint; name the one under the mouse. Returns its index or None."""
    pts = project(view_proj, world[joints, :3, 3], viewport)
    draw = imgui.get_background_draw_list()
    col = imgui.get_color_u32((1.0, 0.7, 0.2, 1.0))
    for x, y in pts:
        if np.isfinite(x):
            draw.add_circle_filled((float(x), float(y)), 2.5, col)
    mouse = imgui.get_mouse_pos()
    d = np.hypot(pts[:, 0] - mouse.x, pts[:, 1] - mouse.y)
    if not np.any(np.isfinite(d)):
        return None
    k = int(np.nanargmin(d))
    if d[k] > radius or imgui.get_io().want_capture_mouse:
        return None
    imgui.set_tooltip(names[int(joints[k])])
    return int(joints[k])


def highlight_joint(skeleton, world: np.ndarray, joint: int, view_proj, viewport) -> list[float] | None:
    """The selected joint: a ring, its bone to the parent and to each child, its name. Returns
    where it is drawn (window pixels) or None when it is off screen / not posed."""
    parents = skeleton.parents
    ends = [joint] + ([int(parents[joint])] if parents[joint] >= 0 else []) + \
        [int(c) for c in np.flatnonzero(parents == joint)]
    pts = project(view_proj, world[ends, :3, 3], viewport)
    x, y = pts[0]
    if not np.isfinite([x, y]).all():
        return None
    draw = imgui.get_background_draw_list()
    ring, bone = imgui.get_color_u32((0.25, 0.95, 1.0, 1.0)), imgui.get_color_u32((0.25, 0.95, 1.0, 0.85))
    for px, py in pts[1:]:
        if np.isfinite([px, py]).all():
            draw.add_line((float(x), float(y)), (float(px), float(py)), bone, 3.0)
    draw.add_circle((float(x), float(y)), 7.0, ring, 0, 2.5)
    draw.add_circle_filled((float(x), float(y)), 3.0, ring)
    draw.add_text((float(x) + 10, float(y) - 8), ring, str(skeleton.names[joint]))
    return [float(x), float(y)]


def label(text: str, x: float, y: float):
    imgui.get_background_draw_list().add_text((x, y), imgui.get_color_u32((0.9, 0.9, 0.9, 1.0)), text)
