"""The timeline (ui.timeline, ui.timebase): full width at the bottom, frames at the clip's
rate, a loop in / out range, key ticks per selected bone that never merge, a clip list."""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui

from tests.xwindow import BUNDLED
from viewer.ui import layout
from viewer.ui.timeline import MIN_TICK_PX, nice_frame_step, thinned


def test_ticks_stay_apart_however_dense_the_keys():
    keys = np.arange(0, 20, 1 / 120)  # 2400 keys, BrainStem-like
    for width in (300.0, 1200.0):
        shown, every = thinned(keys, 0.0, 20.0, width)
        assert every > 1 and np.min(np.diff(shown)) * width / 20.0 >= MIN_TICK_PX
    shown, every = thinned(keys, 5.0, 5.5, 1200.0)  # zoomed in: every key
    assert every == 1 and len(shown) == 61
    assert [nice_frame_step(f, 1000) for f in (10, 100, 500, 3000)] == [1, 10, 50, 200]


def _fbx_like_clip():
    """Two joints keyed at the same 30 fps frames, one track's times rounded through float32 the way
    an FBX take's curves disagree (by up to ~1e-6 s at 17 s)."""
    from viewer.anim.clip import Channel, build_clip

    t = np.arange(506) / 30.0
    rot = np.tile([0.0, 0.0, 0.0, 1.0], (len(t), 1))
    return build_clip("take", [Channel(0, "rotation", "LINEAR", t, rot),
                               Channel(1, "translation", "LINEAR", t.astype(np.float32).astype(float),
                                       np.zeros((len(t), 3)))]), len(t)


def test_keys_a_hair_apart_are_one_key_so_the_timeline_shows_them():
    """FBX showed "963 keys (every 5642979th shown ...)" and one tick: the curves' times, a float32
    rounding apart, counted twice, and the 7e-9 s between twins set the thinning."""
    from viewer.ui import timebase

    clip, frames = _fbx_like_clip()
    keys = timebase.key_times(clip)
    assert len(keys) == frames and timebase.clip_rate(clip) == 30.0
    shown, every = thinned(keys, clip.start, clip.duration, 1200.0)
    assert every == 2 and len(shown) == frames // 2 + frames % 2
    assert len(timebase.joint_key_times(clip, 1)) == frames
    assert len(clip.key_times) == frames  # stepping key to key (playback.controller) uses the same keys


def test_the_shared_fbx_takes_keys_are_its_frames():
    from tests.conftest import shared_model
    from viewer.io import load
    from viewer.ui import timebase

    clip = load(shared_model("fbx/mixamo.fbx")).clips[0]
    keys = timebase.key_times(clip)
    assert len(keys) == timebase.frame_count(clip) == 506
    assert thinned(keys, clip.start, clip.duration, 1200.0)[1] <= 2


def test_the_timeline_scrubs_in_frames_and_holds_a_loop_range(gui, monkeypatch, tmp_path):
    """The window's timeline over a session in process (once a window test): clicks on the track, I and O."""
    from tests.ui.inprocess_app import HeadlessUi, windowless_app
    from viewer.io import load
    from viewer.playback.schedule import play
    from viewer.playback.state import AnimState

    key = imgui.Key
    app = windowless_app(monkeypatch, tmp_path, load(BUNDLED), AnimState(actions=play("walk"), playing=False))
    session = app.session
    session.view.selected_joint = session.model.skeleton.index("chest")  # --select chest
    ui = HeadlessUi(session, app)
    try:
        ui.frame()
        ui.frame()
        x0, y0, x1, y1 = layout._rects["timeline track"]
        assert x0 < 20 and x1 > 1260 and y1 > 700  # the window's width, at the bottom
        assert ui.shown()["timeline keys chest"] == [34, 1]
        y = (y0 + y1) / 2
        x0, x1 = ui.shown()["timeline axis"]  # the time axis: right of the contact labels
        ui.click(x0 + (x1 - x0) * 0.25, y)
        ui.frame()
        first = ui.shown()["timeline frame"]
        assert first == round(first) and 7 <= first <= 9  # a whole frame, a quarter into 34 frames
        ui.frame(mouse=(900, 300))
        ui.frame(keys=(key.i,))
        ui.click(x0 + (x1 - x0) * 0.6, y)
        ui.frame(mouse=(900, 300))
        ui.frame(keys=(key.o,))
        view = session.snapshot()["view"]
        lo, hi = view["loop_range"]
        assert view["loop_clip"] == "walk" and abs(lo * 30 - first) < 1e-3 and hi > lo
        ui.frame(keys=(key.space,))
        frames = []
        for _ in range(12):
            ui.frame(dt=0.05)  # 20 fps, as the window draws on a loaded machine
            frames.append(ui.shown()["timeline frame"])
        assert all(lo * 30 - 1e-3 <= f <= hi * 30 + 1e-3 for f in frames), (lo * 30, hi * 30, frames)
        assert len(set(frames)) > 3  # it plays, round and round the range
    finally:
        ui.close()


def test_the_clip_list_shows_lengths_and_plays_a_clip(gui, monkeypatch, tmp_path):
    """The panel over a session in process (once a window test)."""
    from tests.ui.inprocess_app import HeadlessUi, windowless_session
    from viewer.io import load
    from viewer.playback.schedule import play
    from viewer.playback.state import AnimState

    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), AnimState(actions=play("walk"),
                                                                                 playing=False))
    ui = HeadlessUi(session)
    try:
        ui.frame(open_trees=("clips (",))
        assert "clip row ride" in layout._rects  # the clip list, one row per clip
        ui.frame(open_trees=("clips (",), press=("ride",))
        ui.frame()
        assert ui.shown()["clip"] == "ride"
    finally:
        ui.close()
