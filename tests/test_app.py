"""The window (viewer.app) driven like a user: the shake slider, opening good and bad files (one window
for the three); a still frame's anti-aliasing, App's scene in process."""

from __future__ import annotations

import numpy as np
import pytest

from tests.xwindow import BUNDLED, Viewer, needs_x


@pytest.fixture(scope="module")
def skater(display, tmp_path_factory):
    """One window for the module's checks, in order (the good file last: it replaces the skater)."""
    v = Viewer(display, tmp_path_factory.mktemp("app"), str(BUNDLED), "--clip", "ride", "--time", "0.53",
               "--paused", "--shake", "arm-shake")
    try:
        yield v
        assert v.quit() == 0
    finally:
        v.kill()
    assert "Traceback" not in v.output()


@needs_x
def test_shake_slider_changes_the_frame_and_zero_amplitude_equals_no_shake(skater):
    v = skater
    v.type_into_slider("amplitude", "0")
    still = v.screenshot()
    v.type_into_slider("amplitude", "1.5")
    shaken = v.screenshot()
    v.click("shake")  # the shake off altogether
    plain = v.screenshot()
    assert still.shape == (720, 1280, 3)
    np.testing.assert_array_equal(v.scene(still), v.scene(plain))  # amplitude 0 is no shake at all
    changed = np.abs(v.scene(shaken).astype(int) - v.scene(plain).astype(int)).max(axis=2) > 16
    assert changed.mean() > 0.002, "raising the amplitude did not move the character"


@needs_x
def test_a_broken_file_leaves_the_window_and_the_model(skater, tmp_path):
    """And its error is a notice over the scene that never pushes the panel down (once tests/ui/test_notify.py's
    window of its own)."""
    v = skater
    broken = tmp_path / "broken.glb"
    broken.write_bytes(b"glTF\x02\x00\x00\x00\xff\xff\x00\x00" + b"\x00" * 16)
    where = v.layout()["amplitude"]
    before = v.screenshot()
    v.open_path(broken)
    v.wait(lambda: "error: broken.glb: truncated GLB" in v.output(), 20, "the error message")
    v.wait(lambda: any("truncated GLB" in n for n in v.layout()["__shown__"]["notices"]), 20, "the notice")
    assert v.layout()["amplitude"] == where, "the error pushed the panel down"
    img = v.screenshot()
    x0, y0, x1, y1 = (int(c) for c in v.layout()["notice 0 close"])
    assert x0 > v.scene_rect()[0] and img[y0:y1, x0:x1].std() > 10  # over the scene, drawn
    v.click("notice 0 close")  # the notice sits over the scene until dismissed
    assert v.layout()["__shown__"]["notices"] == []
    after = v.screenshot()
    np.testing.assert_array_equal(v.scene(before), v.scene(after))  # still the skater, same frame
    # a FIFO typed in (issue 9): tests/test_session.py::test_a_bad_file_leaves_the_model_with_one_error


@needs_x
def test_opening_a_good_file_switches_the_model(skater, tmp_path):
    from tests.render.models import twisted_pair

    v = skater
    other = tmp_path / "twist.glb"
    twisted_pair(other)
    before = v.screenshot()
    v.open_path(other)
    v.wait(lambda: f"opened {other}" in v.output(), 20, "the new model")
    after = v.screenshot()
    assert (np.abs(v.scene(before).astype(int) - v.scene(after).astype(int)).max(axis=2) > 16).mean() > 0.01


def test_a_still_frame_is_drawn_with_msaa_when_moving_frames_are_not(monkeypatch, tmp_path):
    """--msaa 0 (llvmpipe's default): a paused frame gets 4x all the same, the same pixels as --msaa 4;
    --still-msaa 0 keeps it aliased. App's scene on the headless context, at the window's scene size
    (once three window starts; a real window's MSAA: tests/render/test_screen.py)."""
    from tests.ui.test_still_frame import scene_app
    from viewer.playback.schedule import play

    scenes = {}
    for name, (msaa, still_msaa) in (("still", (0, 4)), ("never", (0, 0)), ("always", (4, 4))):
        app, screen, _ = scene_app(monkeypatch, tmp_path, (900, 580))
        try:
            app.session.engine.state.actions = play("walk")
            app.session.view.msaa, app.session.view.still_msaa = msaa, still_msaa
            pose = app.session.engine.evaluate(0.2)
            for _ in range(5):  # paused: the same frame, past STILL_FRAMES
                app._draw_scene(app.scene_views([pose]))
            scenes[name] = screen.read_rgb().astype(int)
        finally:
            app.scene_target and app.scene_target.release()
            app.renderer.release()
            screen.release()
    edges = (np.abs(scenes["still"] - scenes["never"]).max(axis=2) > 24).mean()
    assert 0.0005 < edges < 0.05, f"{edges:.4f} of the pixels changed: anti-aliasing touches the edges only"
    assert (np.abs(scenes["still"] - scenes["always"]).max(axis=2) > 4).mean() < 0.0005
