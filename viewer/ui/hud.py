"""What shows over the scene besides the panel: the HUD when the panel is hidden, the view
gizmo, and the shortcut help (F1 or ?)."""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui

from . import layout, timebase
from .controls import SHORTCUTS, escape_for

AXES = (("x", (1, 0, 0), (0.95, 0.35, 0.35, 1.0), "right", "left"),
        ("y", (0, 1, 0), (0.45, 0.9, 0.4, 1.0), "top", "bottom"),
        ("z", (0, 0, 1), (0.4, 0.6, 1.0, 1.0), "front", "back"))
# the camera's (yaw, pitch) in degrees that looks at the model from each side
VIEWS = {"front": (0.0, 0.0), "back": (180.0, 0.0), "right": (90.0, 0.0), "left": (-90.0, 0.0),
         "top": (0.0, 89.0), "bottom": (0.0, -89.0)}


def draw_hud(host, x: float, y: float):
    """Clip, frame and fps in the scene's top left corner (shown while the panel is hidden)."""
    current, st = host.current(), host.state
    if current is None:
        text = "rest pose"
    else:
        clip, t = current.clip, current.time_at(st.time)
        text = (f"{clip.name}  frame {timebase.frame_at(clip, t):.0f} / {timebase.frame_count(clip) - 1}"
                f"  ({timebase.clip_rate(clip):g} fps clip)")
    text += f"   {host.stats.fps:.0f} fps   {'playing' if st.playing else 'paused'}   Tab: panel  F1: help"
    draw = imgui.get_foreground_draw_list()
    size = imgui.calc_text_size(text)
    draw.add_rect_filled((x + 6, y + 6), (x + size.x + 16, y + size.y + 14), imgui.get_color_u32((0, 0, 0, 0.55)), 4)
    draw.add_text((x + 11, y + 10), imgui.get_color_u32((0.92, 0.92, 0.92, 1.0)), text)
    layout.show("hud", text)


def draw_gizmo(view_matrix: np.ndarray, centre: tuple[float, float], radius: float) -> str | None:
    """The world axes as the camera sees them; a click on an axis end returns the view along it."""
    draw = imgui.get_foreground_draw_list()
    cx, cy = centre
    draw.add_circle_filled((cx, cy), radius * 1.25, imgui.get_color_u32((0.1, 0.1, 0.12, 0.55)))
    mouse, clicked, picked = imgui.get_mouse_pos(), imgui.is_mouse_clicked(imgui.MouseButton_.left), None
    ends = []
    for name, axis, colour, pos_view, neg_view in AXES:
        d = view_matrix[:3, :3] @ np.asarray(axis, float)  # camera space: x right, y up, z towards the eye
        for sign, target in ((1, pos_view), (-1, neg_view)):
            ends.append((sign * d[2], name, sign, colour, target, cx + sign * d[0] * radius, cy - sign * d[1] * radius))
    for _, name, sign, colour, target, ex, ey in sorted(ends):  # far ends first
        col = imgui.get_color_u32(colour if sign > 0 else (*colour[:3], 0.45))
        if sign > 0:
            draw.add_line((cx, cy), (ex, ey), col, 2.0)
        draw.add_circle_filled((ex, ey), radius * 0.22, col)
        if sign > 0:
            draw.add_text((ex - 3.5, ey - 7), imgui.get_color_u32((0, 0, 0, 1)), name.upper())
        layout.put(f"gizmo {target}", (ex - 6, ey - 6), (ex + 6, ey + 6))
        if clicked and (mouse.x - ex) ** 2 + (mouse.y - ey) ** 2 < (radius * 0.25) ** 2:
            picked = target
    return picked


def draw_help(open_: bool) -> bool:
    """The shortcut list, centred; returns whether it stays open (Esc or its close box close it)."""
    if not open_:
        layout.show("help", False)
        return False
    display = imgui.get_io().display_size
    imgui.set_next_window_pos((display.x / 2, display.y / 2), imgui.Cond_.always, (0.5, 0.5))
    imgui.set_next_window_bg_alpha(0.94)
    flags = imgui.WindowFlags_.always_auto_resize | imgui.WindowFlags_.no_collapse \
        | imgui.WindowFlags_.no_saved_settings
    _, keep = imgui.begin("Shortcuts (F1 or ? to close)", True, flags)
    if imgui.begin_table("shortcuts", 2, imgui.TableFlags_.row_bg | imgui.TableFlags_.sizing_fixed_fit):
        for s in SHORTCUTS:
            imgui.table_next_row()
            imgui.table_next_column()
            imgui.text(s.keys)
            imgui.table_next_column()
            imgui.text(s.does)
        imgui.end_table()
    layout.put("help", imgui.get_window_pos(), (imgui.get_window_pos().x + imgui.get_window_width(),
                                                imgui.get_window_pos().y + imgui.get_window_height()))
    escape = escape_for("help")
    imgui.end()
    layout.show("help", bool(keep))
    return bool(keep) and not escape
