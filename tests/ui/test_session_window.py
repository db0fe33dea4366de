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


@needs_x
def test_the_next_start_restores_the_window_size_and_sections_and_recent_lists_the_model(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--paused", session=True)
    try:
        recent = json.loads((tmp_path / "config" / "viewer" / "recent.json").read_text())
        assert recent == [str(BUNDLED.resolve())]  # named on the command line, listed under File > Recent
        v.click("header Noise and springs")
        assert v.state()["sections"]["Noise and springs"]
        assert v.quit() == 0
    finally:
        v.kill()
    path = tmp_path / "config" / "viewer" / "session.json"
    saved = json.loads(path.read_text())
    assert saved["window"] == [1280, 720] and saved["sections"]["Noise and springs"] and saved["sections"]["Playback"]
    saved["window"] = [1000, 640]
    path.write_text(json.dumps(saved))
    v = Viewer(display, tmp_path, session=True, size=None)
    try:
        s = v.state()
        assert s["window"] == [1000, 640] and s["sections"]["Noise and springs"]
        assert v.quit() == 0
    finally:
        v.kill()
