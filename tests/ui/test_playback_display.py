"""No stale panel state: after a cross-fade or "Play after clip" the panel shows what plays;
the clock shows the clip's own time and frame, never the unbounded playback time."""

from __future__ import annotations

import time

from tests.xwindow import BUNDLED, Viewer, needs_x


@needs_x
def test_the_clock_shows_clip_time_and_frames_not_the_running_total(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--clip", "walk", "--time", "281.35", "--paused")
    try:
        shown = v.layout()["__shown__"]
        assert v.state()["state"]["time"] == 281.35
        assert 0.0 <= shown["clip time"] <= 1.1 + 1e-6  # walk is 1.1 s long
        assert abs(shown["frame"] - shown["clip time"] * 30) < 0.01  # keyed at 30 fps
        assert v.quit() == 0
    finally:
        v.kill()


@needs_x
def test_after_a_crossfade_the_panel_follows_the_new_clip(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--clip", "idle")  # the fade target defaults to walk
    try:
        v.click("header Transitions and layers")
        v.wait(lambda: "Cross-fade now" in v.layout(), 10, "the transitions section")
        v.click("Cross-fade now")
        time.sleep(1.5)  # the 0.5 s fade is over
        shown = v.layout()["__shown__"]
        assert shown["clip"] == "walk"
        assert 0.0 <= shown["clip time"] <= 1.1 + 1e-6
        assert v.quit() == 0
    finally:
        v.kill()
