"""The heat map's legend: the skin-weight colour ramp lit.frag paints (dark blue 0 -> cyan -> green ->
yellow -> dark red 1) as a bar over the scene, with the bone it shows."""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui

from . import layout

STEPS = 16  # segments of the drawn ramp


def heat_colour(w) -> np.ndarray:
    """lit.frag's heat(w), (..., 3) in [0, 1] (display colours: the shader squares them to linear
    for the lighting, which the legend leaves out)."""
    w = np.clip(np.asarray(w, float), 0.0, 1.0)[..., None]
    return np.clip(1.5 - np.abs(4.0 * w - np.array([3.0, 2.0, 1.0])), 0.0, 1.0)


def draw_heat_legend(bone: str, x: float, y: float, scale: float = 1.0) -> None:
    """The ramp from (x, y) (top left, window pixels), 0 and 1 at its ends, the bone above it."""
    draw = imgui.get_background_draw_list()
    w, h = 180.0 * scale, 10.0 * scale
    text = imgui.get_color_u32((0.9, 0.9, 0.9, 1.0))
    draw.add_text((x, y), text, f"skin weight of {bone}")
    top = y + imgui.get_text_line_height() + 4 * scale
    colours = [imgui.get_color_u32((*heat_colour(k / STEPS), 1.0)) for k in range(STEPS + 1)]
    for k in range(STEPS):
        x0, x1 = x + w * k / STEPS, x + w * (k + 1) / STEPS
        a, b = colours[k], colours[k + 1]
        draw.add_rect_filled_multi_color((x0, top), (x1, top + h), a, b, b, a)
    draw.add_text((x, top + h + 2 * scale), text, "0")
    draw.add_text((x + w - imgui.calc_text_size("1").x, top + h + 2 * scale), text, "1")
    layout.put("heat legend", (x, y), (x + w, top + h))
    layout.show("heat legend", bone)
