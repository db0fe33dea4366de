"""The heat map has a legend (issue 25): lit.frag's ramp, 0 and 1 at its ends, the bone named."""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui

from tests.conftest import ROOT
from viewer.ui import layout
from viewer.ui.heat_legend import draw_heat_legend, heat_colour


def test_the_ramp_is_the_shaders():
    np.testing.assert_allclose(heat_colour([0.0, 0.25, 0.5, 0.75, 1.0]),  # dark blue .. green .. dark red
                               [[0, 0, 0.5], [0, 0.5, 1], [0.5, 1, 0.5], [1, 0.5, 0], [0.5, 0, 0]])
    frag = (ROOT / "shaders" / "lit.frag").read_text()
    assert "1.5 - abs(4.0 * w - 3.0), 1.5 - abs(4.0 * w - 2.0), 1.5 - abs(4.0 * w - 1.0)" in frag


def test_the_legend_draws_with_the_bone(monkeypatch):
    imgui.create_context()
    try:
        io = imgui.get_io()
        io.set_ini_filename("")
        io.display_size, io.delta_time = (800, 600), 1 / 60
        io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
        layout.enable(True)
        imgui.new_frame()
        draw_heat_legend("upperarm_l", 400.0, 30.0)
        imgui.render()
        assert layout._shown["heat legend"] == "upperarm_l"
        x0, y0, x1, y1 = layout.rect("heat legend")
        assert x0 == 400.0 and x1 > x0 + 100 and y1 > y0
    finally:
        layout.enable(False)
        imgui.destroy_context()
