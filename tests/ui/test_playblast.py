"""Playblast from the window (issue 25's feature): the Record button hands the path to the app, which
records the 3D view over the playing clip at its rate, one frame per window frame, into a GIF, a
folder of PNGs or (through ffmpeg) an MP4, then puts the clock back. App on the headless context."""

from __future__ import annotations

import os
import stat

import numpy as np
from PIL import Image

from tests.ui.test_panel import fake_app, frames
from tests.ui.test_still_frame import SIZE, scene_app
from tests.xwindow import BUNDLED, Viewer, needs_x
from viewer.playback.schedule import play
from viewer.ui.timebase import clip_rate, frame_count


def _record(app, path) -> int:
    app._start_playblast(str(path))
    steps = 0
    while app.playblast is not None:
        app._step_playblast()
        steps += 1
        if app.playblast is not None and app.playblast.finishing is not None:
            app.playblast.finishing.join(60)  # the file is written on a thread: the window would draw on
        assert steps < 10000
    return steps


def _delays(gif) -> list[int]:
    out = []
    for k in range(gif.n_frames):
        gif.seek(k)
        out.append(gif.info["duration"])
    return out


def test_a_60_fps_gif_records_every_second_frame_at_3_hundredths(monkeypatch, tmp_path):
    from viewer.ui import timebase

    monkeypatch.setattr(timebase, "clip_rate", lambda clip: 60.0)  # the walk as a 60 fps clip
    app, screen, _ = scene_app(monkeypatch, tmp_path)
    try:
        app.session.engine.state.actions = play("walk")
        n = len(range(0, frame_count(app.session.engine.current_clip()), 2))
        _record(app, tmp_path / "walk60.gif")
        gif = Image.open(tmp_path / "walk60.gif")
        assert gif.n_frames == n and _delays(gif) == [30] * n  # not 17 ms, stored as 1/100 s (plays 6x slow)
        assert any("frames at 30 fps" in text for _, text, _ in app.session.view.notices)
    finally:
        app.scene_target and app.scene_target.release()
        app.renderer.release()
        screen.release()


def test_gif_delays_are_whole_hundredths_and_at_least_two():
    from viewer.render.playblast import FrameWriter
    from viewer.ui.playblast import gif_every

    assert [gif_every(r) for r in (24, 30, 50, 60, 120)] == [1, 1, 1, 2, 3]
    delays = {fps: FrameWriter.__new__(FrameWriter) for fps in (24, 30, 40, 100)}
    for fps, w in delays.items():
        w.fps = fps
    assert {fps: w.delay_ms for fps, w in delays.items()} == {24: 40, 30: 30, 40: 20, 100: 20}


def test_a_gif_spools_its_frames_to_disk_not_memory(tmp_path):
    from viewer.render.playblast import FrameWriter

    w = FrameWriter(tmp_path / "a.gif", "gif", 30, (64, 48))
    rng = np.random.default_rng(0)
    for _ in range(3):
        w.add(rng.integers(0, 255, (48, 64, 3), dtype=np.uint8))
    assert not getattr(w, "images", None)  # no RGB frames held
    spool = w.spool
    assert len(list(spool.glob("*.png"))) == 3
    w.finish()
    assert not spool.exists() and Image.open(tmp_path / "a.gif").n_frames == 3


def test_an_error_mid_recording_ends_it_with_a_notice(monkeypatch, tmp_path):
    app, screen, _ = scene_app(monkeypatch, tmp_path)
    try:
        app.session.engine.state.actions = play("walk")
        app._start_playblast(str(tmp_path / "bad.gif"))
        app._step_playblast()
        blast = app.playblast
        blast.pose_at = lambda t: (_ for _ in ()).throw(ValueError("a pose went wrong"))
        app._step_playblast()
        assert app.playblast is None and blast.target is None and app.session.view.playblast_progress is None
        assert any("error: playblast: a pose went wrong" in text for _, text, _ in app.session.view.notices)
    finally:
        app.scene_target and app.scene_target.release()
        app.renderer.release()
        screen.release()


def test_a_gif_and_a_png_folder_of_the_clip_at_its_rate(monkeypatch, tmp_path):
    app, screen, _ = scene_app(monkeypatch, tmp_path)
    try:
        st = app.session.engine.state
        st.actions, st.time, st.playing = play("walk"), 0.4, True
        clip = app.session.engine.current_clip()
        n = frame_count(clip)
        assert _record(app, tmp_path / "walk.gif") >= n  # then a few while the file is written
        gif = Image.open(tmp_path / "walk.gif")
        assert gif.n_frames == n and gif.size == SIZE  # the whole view: no panel here
        assert _delays(gif) == [30] * n  # 30 fps: 3/100 s a frame, read back from the file
        assert st.time == 0.4 and st.playing and app.session.view.playblast_progress is None  # the clock back
        assert any("playblast: " in text and "walk.gif" in text for _, text, _ in app.session.view.notices)
        gif.seek(0)
        assert np.asarray(gif.convert("RGB")).std() > 5  # a picture, not a blank
        view = app.session.view
        view.loop_range, view.loop_clip = (clip.start, clip.start + 0.5), "walk"  # just the loop range
        _record(app, tmp_path / "frames")
        pngs = sorted((tmp_path / "frames").glob("frame_*.png"))
        assert len(pngs) == int(round(0.5 * clip_rate(clip))) + 1
        a, b = (np.asarray(Image.open(p)).astype(int) for p in (pngs[0], pngs[-1]))
        assert np.abs(a - b).max() > 16  # it walked
    finally:
        app.scene_target and app.scene_target.release()
        app.renderer.release()
        screen.release()


def test_an_mp4_goes_through_ffmpeg_and_cancel_stops(monkeypatch, tmp_path):
    fake = tmp_path / "bin" / "ffmpeg"  # stands in for ffmpeg: what it reads, and the file it names
    fake.parent.mkdir()
    fake.write_text('#!/bin/sh\nfor a; do out="$a"; done\ncat > "$out.raw"\necho "$@" > "$out.args"\n: > "$out"\n')
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", f"{fake.parent}{os.pathsep}{os.environ['PATH']}")
    app, screen, _ = scene_app(monkeypatch, tmp_path)
    try:
        app.session.engine.state.actions = play("walk")
        n = frame_count(app.session.engine.current_clip())
        _record(app, tmp_path / "walk.mp4")
        raw = (tmp_path / "walk.mp4.raw").read_bytes()
        assert len(raw) == n * SIZE[0] * SIZE[1] * 3
        assert f"-s {SIZE[0]}x{SIZE[1]} -r {clip_rate(app.session.engine.current_clip()):g}" in \
            (tmp_path / "walk.mp4.args").read_text()
        app._start_playblast(str(tmp_path / "cut.gif"))
        app._step_playblast()
        assert 0 < app.session.view.playblast_progress < 1
        app._step_playblast(cancel=True)
        assert app.playblast is None and not (tmp_path / "cut.gif").exists()
        assert any(text == "playblast cancelled" for _, text, _ in app.session.view.notices)
        app._start_playblast(str(tmp_path / "cut2.gif"))
        app._step_playblast()
        app.session.open(str(BUNDLED))  # another model (here the same file again): the recording stops first
        assert app.playblast is None and app.session.view.playblast_progress is None
    finally:
        app.scene_target and app.scene_target.release()
        app.renderer.release()
        screen.release()


def test_the_record_button_hands_the_path_to_the_app(gui, monkeypatch):
    from imgui_bundle import imgui

    from tests.conftest import ROOT
    from viewer.io import load
    from viewer.playback.state import AnimState
    from viewer.ui import layout, playblast

    monkeypatch.setenv("XDG_CONFIG_HOME", "/tmp/the-config")
    app = fake_app(load(ROOT / "assets" / "skater.glb"), AnimState(actions=play("walk")))
    playblast._MEMORY.update(path=None, default=None)
    layout.enable(True)
    try:
        frames(app, 1)
    finally:
        layout.enable(False)
    assert layout._shown["playblast target"] == "/tmp/the-config/viewer/playblasts/skater.gif"  # not ./out
    real = imgui.button
    monkeypatch.setattr(imgui, "button", lambda label, *a: label == "Record playblast" or real(label, *a))
    playblast._MEMORY["path"] = "out/walk.gif"
    assert frames(app, 1).playblast == "out/walk.gif"
    app.view.loop_range, app.view.loop_clip = (0.0, 0.5), "walk"
    layout.enable(True)
    try:
        frames(app, 1)
    finally:
        layout.enable(False)
    assert layout._shown["playblast frames"] == 16  # the loop range's frames, not the clip's 34
    app.view.playblast_progress = 0.5
    assert frames(app, 1).playblast is None  # recording: a progress bar and Cancel instead


@needs_x
def test_a_playblast_from_the_window_writes_the_gif_and_the_window_draws_on(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--clip", "walk", "--paused")
    try:
        v.click("header Playblast")
        v.click("playblast record")
        v.wait(lambda: "playblast: " in v.output(), 60, "the playblast")
        gif = Image.open(tmp_path / "config" / "viewer" / "playblasts" / "skater.gif")  # not the cwd's out/
        x0, y0, x1, y1 = v.scene_rect()
        assert gif.n_frames == 34 and abs(gif.size[0] - (x1 - x0)) <= 1 and abs(gif.size[1] - (y1 - y0)) <= 1
        img = v.screenshot()
        px0, py0, px1, py1 = (int(c) for c in v.layout()["panel"])
        assert img[py0:py1, px0:px1].std() > 10 and v.scene(img).std() > 10  # the panel and the scene drawn
        assert v.quit() == 0
    finally:
        v.kill()


def test_the_recording_keeps_the_camera_and_pose_of_its_start(monkeypatch, tmp_path):
    app, screen, _ = scene_app(monkeypatch, tmp_path)
    try:
        st = app.session.engine.state
        st.actions, st.time = play("walk"), 0.0
        _record(app, tmp_path / "plain")
        app._start_playblast(str(tmp_path / "meddled"))
        app._step_playblast()
        app.session.camera.yaw += 90.0  # orbiting mid-recording
        st.actions = play("wave")  # another clip picked mid-recording
        while app.playblast is not None:
            app._step_playblast()
            if app.playblast is not None and app.playblast.finishing is not None:
                app.playblast.finishing.join(60)
        plain = sorted((tmp_path / "plain").glob("*.png"))
        meddled = sorted((tmp_path / "meddled").glob("*.png"))
        assert len(plain) == len(meddled) > 10
        for a, b in zip(plain, meddled, strict=True):
            np.testing.assert_array_equal(np.asarray(Image.open(a)), np.asarray(Image.open(b)))
    finally:
        app.scene_target and app.scene_target.release()
        app.renderer.release()
        screen.release()


def test_closing_the_window_mid_recording_drops_its_temporary_frames(monkeypatch, tmp_path):
    from types import SimpleNamespace

    app, screen, _ = scene_app(monkeypatch, tmp_path)
    released = []
    try:
        app.session.engine.state.actions = play("walk")
        app._start_playblast(str(tmp_path / "cut.gif"))
        app._step_playblast()
        spool = app.playblast.writer.spool
        assert len(list(spool.glob("*.png"))) == 1
        app.ui = SimpleNamespace(shutdown=lambda: None)
        app.window.destroy = lambda: None
        real = app.renderer.release
        app.renderer.release = lambda: released.append(real())
        app.shutdown()
        assert app.playblast is None and not spool.exists() and not (tmp_path / "cut.gif").exists()
    finally:
        released or app.renderer.release()
        screen.release()
