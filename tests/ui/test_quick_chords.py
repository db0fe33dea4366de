"""A quick Ctrl+Q (xdotool's 12 ms tap) quits every time (issue 25, item 10). Within one slow frame
ImGui's input queue can apply the tap's Ctrl release in the frame that sees its Q press, so ImGui's
key state never shows Ctrl+Q; the window's key callback reports each press with the modifiers held
at that press (ui.host.Host.chords), and the Ctrl shortcuts read those."""

from __future__ import annotations

import subprocess
from types import SimpleNamespace

from imgui_bundle import imgui

from tests.conftest import shared_model
from tests.xwindow import Viewer, needs_x
from viewer.ui.controls import handle_shortcuts
from viewer.ui.requests import Requests
from viewer.view_state import ViewState


def _frame(host, events=()):
    for e in events:
        e()
    imgui.new_frame()
    requests = Requests()
    handle_shortcuts(host, requests)
    imgui.render()
    return requests


def _tap_in_one_frame(io, host):
    """Ctrl down in one frame; Q down, Ctrl up, Q up in the next, as a 12 ms tap lands in a slow frame."""
    key = imgui.Key
    _frame(host, [lambda: io.add_key_event(key.mod_ctrl, True), lambda: io.add_key_event(key.left_ctrl, True)])
    return _frame(host, [lambda: io.add_key_event(key.q, True), lambda: io.add_key_event(key.mod_ctrl, False),
                         lambda: io.add_key_event(key.left_ctrl, False), lambda: io.add_key_event(key.q, False)])


def test_a_tap_imgui_sees_without_ctrl_quits_from_the_windows_presses(gui):
    host = SimpleNamespace(view=ViewState(), state=SimpleNamespace(playing=True), chords=None,
                           step_key=lambda d: None)
    assert not _tap_in_one_frame(gui, host).quit  # what ImGui's state alone makes of it
    host.chords = [("q", True, False, False)]  # the window's callback saw Ctrl held at the Q press
    actions = _tap_in_one_frame(gui, host)
    assert actions.quit and not actions.undo and host.state.playing
    host.chords = [("z", True, True, False)]
    assert _frame(host).redo and not _frame(host).undo


@needs_x
def test_a_quick_ctrl_q_quits_every_fresh_window(display, tmp_path):
    xbot = shared_model("gltf/threejs/Xbot.glb")  # playing: slow frames on llvmpipe, where taps were lost
    for k in range(3):
        (tmp_path / str(k)).mkdir()
        v = Viewer(display, tmp_path / str(k), str(xbot))
        try:
            subprocess.run(["xdotool", "key", "ctrl+q"], env=v.env, check=True, timeout=20)
            assert v.proc.wait(timeout=15) == 0, f"window {k} ignored the tap"
        finally:
            v.kill()
