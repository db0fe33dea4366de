"""The panel's render-look widgets: PBR or fast shading, the tone map, exposure (anti-aliasing is
the View section's "anti-aliasing" combo)."""

from __future__ import annotations

from imgui_bundle import imgui

from . import layout
from .tips import TIPS

LOOKS = ("pbr", "fast")
TONE_MAPS = ("neutral", "aces")


def look_controls(view) -> None:
    """Edits ``view.look``, ``view.tone_map``, ``view.exposure`` (a view_state.ViewState)."""
    imgui.text("look")
    for look in LOOKS:
        imgui.same_line()
        if imgui.radio_button(look, view.look == look):
            view.look = look
        imgui.set_item_tooltip(TIPS[f"look {look}"])
        layout.mark(f"look {look}")
    if view.look != "pbr":
        return
    imgui.same_line()
    index = TONE_MAPS.index(view.tone_map) if view.tone_map in TONE_MAPS else 0
    imgui.set_next_item_width(110)
    changed, index = imgui.combo("tone map", index, list(TONE_MAPS))
    imgui.set_item_tooltip(TIPS["tone map"])
    layout.mark("tone map")
    if changed:
        view.tone_map = TONE_MAPS[index]
    _, view.exposure = imgui.slider_float("exposure (EV)", view.exposure, -4.0, 4.0, "%.2f")
    imgui.set_item_tooltip(TIPS["exposure"])
    layout.mark("exposure")
