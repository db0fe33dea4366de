"""What the session keeps of the window (issue 25, item 9): its size and which panel sections are
open, restored at the next start; File > Recent lists the model the command line named."""

from __future__ import annotations

import json
from types import SimpleNamespace

from imgui_bundle import imgui

from tests.xwindow import BUNDLED, Viewer, needs_x
from viewer.playback.state import AnimState
from viewer.ui import sections
from viewer.ui import session_file as session


def _frame():
    imgui.new_frame()
    imgui.begin("panel")
    sections.header("Plots")
    sections.header("Playback", True)
    imgui.end()
    imgui.render()
    return sections.open_sections()


def test_sections_open_as_the_session_left_them(bare_gui):
    assert _frame() == {"Plots": False, "Playback": True}
    sections.restore({"Plots": True, "Playback": False, "gone": True})
    assert _frame() == {"Plots": True, "Playback": False}
    assert _frame() == {"Plots": True, "Playback": False}  # set once, then the user's clicks decide


def test_the_window_size_comes_from_size_else_the_session():
    from viewer.app import window_size

    data = session.snapshot(str(BUNDLED), AnimState(),
                            session.ViewState(), {}, session.ViewState(), [], (1000, 640))
    data = json.loads(json.dumps(data))
    assert session.window_size(data) == "1000x640"
    assert window_size(SimpleNamespace(size=None, session=data)) == "1000x640"
    assert window_size(SimpleNamespace(size="800x600", session=data)) == "800x600"
    assert window_size(SimpleNamespace(size=None, session=None)) == "1280x720"
    assert session.window_size({"window": [0, "x"]}) is None and session.window_size({"window": [9, 9]}) is None


def _saved_by_a_session(bare_gui, monkeypatch, tmp_path) -> dict:
    """A session in process (once the first window start): the model the command line named listed
    under File > Recent, the Noise and springs header opened with a click, the session saved."""
    import dataclasses

    from tests.ui.inprocess_app import HeadlessUi, windowless_session
    from viewer.io import load
    from viewer.ui import layout

    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    sess = windowless_session(monkeypatch, tmp_path, load(BUNDLED), AnimState(playing=False))
    sess.options = dataclasses.replace(sess.options, keep=True)
    recent = json.loads((tmp_path / "recent.json").read_text())
    assert recent == [str(BUNDLED.resolve())]  # named on the command line, listed under File > Recent
    ui = HeadlessUi(sess)
    try:
        ui.frame()
        ui.frame(mouse=(30, 360))  # over the panel drawn
        ui.frame(wheel=-3)  # scrolled, as a user would, until the header is in view
        ui.frame()
        x0, y0, x1, y1 = layout._rects["header Noise and springs"]
        assert y1 < layout._rects["panel"][3]
        ui.click((x0 + x1) / 2, (y0 + y1) / 2)
        assert sess.snapshot()["sections"]["Noise and springs"]
    finally:
        ui.close()
    sess.save()  # as Ctrl+Q does
    saved = json.loads((tmp_path / "config" / "viewer" / "session.json").read_text())
    assert saved["window"] == [1280, 720] and saved["sections"]["Noise and springs"] and saved["sections"]["Playback"]
    return saved


@needs_x
def test_the_next_start_restores_the_window_size_and_sections_and_recent_lists_the_model(display, tmp_path,
                                                                                        monkeypatch, bare_gui):
    saved = _saved_by_a_session(bare_gui, monkeypatch, tmp_path)
    saved["window"] = [1000, 640]
    (tmp_path / "config" / "viewer" / "session.json").write_text(json.dumps(saved))
    v = Viewer(display, tmp_path, session=True, size=None)  # the real window: its size, ImGui's headers
    try:
        s = v.state()
        assert s["window"] == [1000, 640] and s["sections"]["Noise and springs"]
        assert v.quit() == 0
    finally:
        v.kill()
