"""The frame loop every window runs (render.window.run_frames): frames until the window closes or the
frame limit, each told the wall time since the last frame less the idle wait (not animation time)."""

from __future__ import annotations

import time

from viewer.render.window import run_frames


class _Window:
    def __init__(self, open_for: int):
        self.left = open_for

    def should_close(self) -> bool:
        self.left -= 1
        return self.left < 0


def test_frames_run_until_the_window_closes_or_the_limit():
    seen = []
    assert len(run_frames(_Window(5), seen.append)) == 5 == len(seen)
    assert len(run_frames(_Window(50), seen.append, max_frames=3)) == 3


def test_an_idle_wait_is_not_animation_time():
    dts = []

    def pace() -> float:  # as App._pace: the seconds the window slept on events
        start = time.perf_counter()
        time.sleep(0.05)
        return time.perf_counter() - start

    run_frames(_Window(4), dts.append, pace=pace)
    assert len(dts) == 4 and max(dts) < 0.04, dts  # the 50 ms waits are not in the frames' dt
    slow = []
    run_frames(_Window(3), lambda dt: (slow.append(dt), time.sleep(0.03)))
    assert min(slow[1:]) >= 0.03  # a frame's own time is
