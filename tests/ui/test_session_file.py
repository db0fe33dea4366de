"""The session file (ui.session_file): Esc never quits, Ctrl+Q does and keeps the session (a real
window), the next start restores it and "Reset to defaults" forgets it (in process, over the file that
window wrote); and the JSON round trip itself."""

from __future__ import annotations

import json

from tests.xwindow import Viewer, needs_x
from viewer.playback.schedule import crossfade, play
from viewer.playback.state import AnimState, Trigger, shake_from_preset
from viewer.ui import session_file as session
from viewer.view_state import ViewState


def test_a_state_survives_its_json_round_trip(tmp_path):
    from viewer import resources
    from viewer.io import load

    model = load(resources.bundled_character())
    st = AnimState(actions=crossfade(model, play("walk"), "ride", 0.4, 0.3, warp=True), time=1.25, speed=0.5,
                   shake_enabled=True, shake=shake_from_preset("hit-react"), triggers=[Trigger("shiver", 2.0)])
    st.spring.enabled, st.spring.chain = True, "ponytail_01"
    data = session.snapshot(str(model.path), st, ViewState(skeleton=True), {"yaw": 1.0}, ViewState(), ["a"])
    session.save(data, tmp_path / "s.json")
    back, warning = session.load(tmp_path / "s.json")
    assert warning is None
    assert session.state_from_dict(back["state"]) == st
    (tmp_path / "bad.json").write_text("{not json")
    assert session.load(tmp_path / "bad.json")[0] is None and "ignoring" in session.load(tmp_path / "bad.json")[1]
    assert session.load(tmp_path / "none.json") == (None, None)


@needs_x
def test_esc_stays_ctrl_q_quits_and_the_next_start_restores_the_session(display, tmp_path, monkeypatch, bare_gui):
    v = Viewer(display, tmp_path, "--clip", "ride", "--paused", "--shake", "arm-shake", session=True)
    try:
        v.click("clip")  # a dropdown open: Esc closes it and the window stays
        v.xdo("key", "Escape")
        v.xdo("key", "Escape")
        assert v.proc.poll() is None, "Esc closed the window"
        v.type_into_slider("amplitude", "0.77")
        v.xdo("key", "s")
        v.drag(900, 400, 980, 430)  # orbit
        before = v.state()
        assert v.quit() == 0
    finally:
        v.kill()
    saved = json.loads((tmp_path / "config" / "viewer" / "session.json").read_text())
    assert saved["state"]["shake"]["amplitude"] == before["state"]["shake"]["amplitude"]
    _next_start_restores_it_and_reset_forgets_it(monkeypatch, tmp_path, saved, before)


def _next_start_restores_it_and_reset_forgets_it(monkeypatch, tmp_path, saved, before):
    """The next start, in process: a bare `viewer` (no model named) over the session the window wrote,
    then File > Reset to defaults."""
    from tests.ui.inprocess_app import HeadlessUi, windowless_session
    from viewer.io import load

    model = session.last_model(saved)  # what read_session picks when no model is named
    restored = windowless_session(monkeypatch, tmp_path, load(model))
    restored.restore(saved, True)  # as App.__init__ does with it
    s = restored.snapshot()
    assert s["model"] == before["model"] and s["state"]["actions"][0]["clip"] == "ride"
    assert abs(s["state"]["shake"]["amplitude"] - 0.77) < 1e-6 and s["view"]["skeleton"]
    assert s["camera"] == before["camera"] and s["camera"]["yaw"] != 25.0
    ui = HeadlessUi(restored)
    try:
        ui.frame(menus=("File",), press=("Reset to defaults",))
    finally:
        ui.close()
    s = restored.snapshot()
    assert not s["view"]["skeleton"] and not s["state"]["shake_enabled"] and s["camera"]["yaw"] == 25.0
