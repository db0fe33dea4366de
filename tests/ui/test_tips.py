"""Words on the panel (ui.tips): every parameter has a tooltip with its units, no two widgets
share a label; the panel scales with the desktop's DPI and draws a TTF font."""

from __future__ import annotations

import collections

from tests.ui.test_panel import fake_app, frames
from tests.xwindow import BUNDLED, Viewer, needs_x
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


@needs_x
def test_the_panel_scales_with_the_desktop(display, tmp_path, monkeypatch):
    from viewer.ui.backend import FONT

    assert FONT.is_file()
    widths = {}
    for scale in ("1", "1.5"):
        monkeypatch.setenv("VIEWER_UI_SCALE", scale)
        v = Viewer(display, tmp_path, str(BUNDLED), "--paused")
        try:
            x0, y0, x1, y1 = v.layout()["amplitude"]
            widths[scale] = (v.layout()["panel"][2], y1 - y0)
            assert v.quit() == 0
        finally:
            v.kill()
    assert abs(widths["1.5"][0] - 1.5 * widths["1"][0]) < 2  # the column
    assert widths["1.5"][1] > 1.35 * widths["1"][1]  # the widgets and their text


@needs_x
def test_the_panel_resizes_and_the_scene_follows(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--paused")
    try:
        x0, y0, x1, y1 = v.layout()["panel"]
        scene = v.scene_rect()
        assert abs(scene[0] - x1) <= 2
        v.drag(int(x1) - 2, int((y0 + y1) / 2), int(x1) + 148, int((y0 + y1) / 2))
        wider = v.layout()["panel"][2]
        assert 120 < wider - x1 < 170
        v.settle(3)
        assert abs(v.scene_rect()[0] - wider) <= 2  # the 3D view starts where the panel ends
        assert abs(v.state()["view"]["panel_width"] - wider) < 1  # kept in the session
        assert v.quit() == 0
    finally:
        v.kill()
