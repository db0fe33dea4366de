"""No stale panel state: after a cross-fade or "Play after clip" the panel shows what plays;
the clock shows the clip's own time and frame, never the unbounded playback time. The panel over a
session in process (these were window tests)."""

from __future__ import annotations

from tests.ui.inprocess_app import HeadlessUi, windowless_session
from tests.xwindow import BUNDLED
from viewer.io import load
from viewer.playback.schedule import play
from viewer.playback.state import AnimState


def test_the_clock_shows_clip_time_and_frames_not_the_running_total(gui, monkeypatch, tmp_path):
    state = AnimState(actions=play("walk"), time=281.35, playing=False)
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), state)
    ui = HeadlessUi(session)
    try:
        ui.frame()
        shown = ui.shown()
        assert session.snapshot()["state"]["time"] == 281.35
        assert 0.0 <= shown["clip time"] <= 1.1 + 1e-6  # walk is 1.1 s long
        assert abs(shown["frame"] - shown["clip time"] * 30) < 0.01  # keyed at 30 fps
    finally:
        ui.close()


def test_after_a_crossfade_the_panel_follows_the_new_clip(gui, monkeypatch, tmp_path):
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), AnimState(actions=play("idle")))
    ui = HeadlessUi(session)  # the fade target defaults to walk
    try:
        ui.frame(press=("Cross-fade now",))
        for _ in range(90):  # 1.5 s: the 0.5 s fade is over
            ui.frame()
        shown = ui.shown()
        assert shown["clip"] == "walk"
        assert 0.0 <= shown["clip time"] <= 1.1 + 1e-6
    finally:
        ui.close()
