"""Words on the panel (ui.tips): every parameter has a tooltip with its units, no two widgets
share a label; the panel scales with the desktop's DPI and draws a TTF font."""

from __future__ import annotations

import collections

from tests.ui.test_panel import fake_app, frames
from tests.xwindow import BUNDLED
from viewer import resources
from viewer.io import load
from viewer.playback.schedule import play
from viewer.playback.state import AnimState, shake_from_preset
from viewer.ui import panel
from viewer.ui.tips import TIPS


def test_every_parameter_has_a_tooltip_and_a_label_of_its_own(gui, monkeypatch):
    drawn = []
    tip = panel._tip
    monkeypatch.setattr(panel, "_tip", lambda label, mark=None: (drawn.append(label), tip(label, mark)))
    model = load(resources.bundled_character())
    state = AnimState(actions=play("walk"), shake_enabled=True, shake=shake_from_preset("arm-shake"))
    state.spring.enabled = state.noise.enabled = True
    app = fake_app(model, state)
    app.view.selected_joint = 3
    panel.MISSING_TIPS.clear()
    frames(app, 1)
    assert not panel.MISSING_TIPS, f"no tooltip for {sorted(panel.MISSING_TIPS)}"
    assert len(drawn) > 40
    twice = [k for k, n in collections.Counter(label.split("##")[0] for label in drawn).items() if n > 1]
    assert not twice, f"labels drawn twice: {twice}"
    assert "rad/s" in TIPS["shake speed"] and "1% of the bind-pose height" in TIPS["trans"]
    assert "attenuation" in TIPS and "per level" in TIPS["attenuation"]


def _window_ui(monkeypatch, tmp_path, scale: float = 1.0):
    """The window's UI in process at ``scale`` (App's ui_scale, the backend's style and font for it)."""
    from tests.ui.inprocess_app import HeadlessUi, windowless_app
    from viewer.ui.backend import style_for

    style_for(scale)
    app = windowless_app(monkeypatch, tmp_path, load(BUNDLED), AnimState(playing=False))
    app.ui_scale = scale
    ui = HeadlessUi(app.session, app)
    for _ in range(3):
        ui.frame()
    return app, ui


def test_the_panel_scales_with_the_desktop(bare_gui, tmp_path, monkeypatch):
    """VIEWER_UI_SCALE gives App its ui_scale; the backend's style and font and the panel follow it
    (in process: a fresh ImGui context per scale, as each window start makes one)."""
    from imgui_bundle import imgui, implot

    from viewer.app import ui_scale
    from viewer.ui import layout
    from viewer.ui.backend import FONT

    assert FONT.is_file()
    widths = {}
    for scale in ("1", "1.5"):
        monkeypatch.setenv("VIEWER_UI_SCALE", scale)
        if scale != "1":  # the next start: a context of its own
            implot.destroy_context()
            imgui.destroy_context()
            imgui.create_context()
            implot.create_context()
            io = imgui.get_io()
            io.set_ini_filename("")
            io.display_size, io.delta_time = (1280, 720), 1 / 60
            io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
        _, ui = _window_ui(monkeypatch, tmp_path, ui_scale(None))
        try:
            x0, y0, x1, y1 = layout._rects["amplitude"]
            widths[scale] = (layout._rects["panel"][2], y1 - y0)
        finally:
            ui.close()
    assert abs(widths["1.5"][0] - 1.5 * widths["1"][0]) < 2  # the column
    assert widths["1.5"][1] > 1.35 * widths["1"][1]  # the widgets and their text


def test_the_panel_resizes_and_the_scene_follows(gui, monkeypatch, tmp_path):
    """The panel's edge dragged in process (once a window test): the 3D view starts where it ends."""
    from viewer.ui import layout

    app, ui = _window_ui(monkeypatch, tmp_path)
    try:
        x0, y0, x1, y1 = layout._rects["panel"]
        scene = layout._rects["scene"]
        assert abs(scene[0] - x1) <= 2
        ui.drag(x1 - 2, (y0 + y1) / 2, x1 + 148, (y0 + y1) / 2)
        wider = layout._rects["panel"][2]
        assert 120 < wider - x1 < 170
        for _ in range(3):
            ui.frame()
        assert abs(layout._rects["scene"][0] - wider) <= 2  # the 3D view starts where the panel ends
        assert abs(app.session.snapshot()["view"]["panel_width"] - wider) < 1  # kept in the session
    finally:
        ui.close()
