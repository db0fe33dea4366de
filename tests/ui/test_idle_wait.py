"""A paused window with nothing changing waits for events instead of redrawing the panel as fast as it
can (a full core at 25-38 fps): App's pacing decision in process, then a real window's CPU time."""

from __future__ import annotations

import time
from types import SimpleNamespace

from tests.ui.inprocess_app import windowless_app
from tests.xwindow import BUNDLED, Viewer, needs_x
from viewer.app import STILL_FRAMES
from viewer.io import load
from viewer.ui.pacing import IDLE_WAIT_S, SETTLE_FRAMES, Pacing


def _app(monkeypatch, tmp_path, **args):
    app = windowless_app(monkeypatch, tmp_path, load(BUNDLED))
    waits = []
    app.window = SimpleNamespace(wait=waits.append)
    app.args = SimpleNamespace(frames=0, fixed_frames=False, record=None, **args)
    app.pacing, app._still = Pacing(), STILL_FRAMES + 1
    app.session.engine.state.playing = False
    return app, waits


def _frames(app, n):
    for _ in range(n):
        app.pacing.after_frame(app._is_still())


def test_a_still_paused_window_waits_for_events(monkeypatch, tmp_path):
    app, waits = _app(monkeypatch, tmp_path)
    _frames(app, SETTLE_FRAMES)
    app._pace()
    assert waits == []  # the frames just after a change draw at full rate
    _frames(app, 2)
    app._pace()
    assert waits == [IDLE_WAIT_S]
    app.pacing.input()  # a mouse move, a key: at once again
    app._pace()
    assert waits == [IDLE_WAIT_S]
    app.session.engine.state.playing = True
    _frames(app, SETTLE_FRAMES + 2)
    app._pace()
    assert waits == [IDLE_WAIT_S]  # playing: never
    app.session.engine.state.playing, app.playblast = False, object()
    _frames(app, SETTLE_FRAMES + 2)
    app._pace()
    assert waits == [IDLE_WAIT_S]  # recording a playblast: never
    app.playblast, app._still = None, 1
    _frames(app, SETTLE_FRAMES + 2)
    app._pace()
    assert waits == [IDLE_WAIT_S]  # the scene still changing (or its 4x frame not drawn yet)


def test_scripted_runs_never_wait(monkeypatch, tmp_path):
    app, waits = _app(monkeypatch, tmp_path)
    app.args.frames = 100  # --frames N (benchmarks, tests stepping frames)
    _frames(app, SETTLE_FRAMES + 2)
    assert app._pace() == 0.0 and waits == []


def _cpu_s(pid: int) -> float:
    import os

    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@needs_x
def test_a_paused_window_sleeps(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--paused")
    try:
        v.settle(20)
        time.sleep(1.0)
        frames, cpu, t = v.frames_drawn(), _cpu_s(v.proc.pid), time.time()
        time.sleep(2.0)
        rate = (v.frames_drawn() - frames) / (time.time() - t)
        busy = (_cpu_s(v.proc.pid) - cpu) / (time.time() - t)
        assert rate <= 1.5 / IDLE_WAIT_S, rate  # about 10 fps, not as fast as it can
        assert busy < 0.6, busy  # not a full core
        v.click("header Playback")  # input wakes it: the click lands
        assert v.quit() == 0
    finally:
        v.kill()
