"""The window (viewer.app) driven like a user: the shake slider, opening good and bad files."""

from __future__ import annotations

import numpy as np

from tests.xwindow import BUNDLED, Viewer, needs_x


@needs_x
def test_shake_slider_changes_the_frame_and_zero_amplitude_equals_no_shake(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--clip", "ride", "--time", "0.53", "--paused",
               "--shake", "arm-shake")
    try:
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
        assert v.quit() == 0
    finally:
        v.kill()


@needs_x
def test_a_broken_file_leaves_the_window_and_the_model(display, tmp_path):
    broken = tmp_path / "broken.glb"
    broken.write_bytes(b"glTF\x02\x00\x00\x00\xff\xff\x00\x00" + b"\x00" * 16)
    v = Viewer(display, tmp_path, str(BUNDLED), "--clip", "walk", "--time", "0.2", "--paused")
    try:
        before = v.screenshot()
        v.open_path(broken)
        v.wait(lambda: "error: broken.glb: truncated GLB" in v.output(), 20, "the error message")
        v.wait(lambda: v.layout()["__shown__"]["notices"], 10, "the notice")
        v.click("notice 0 close")  # the notice sits over the scene until dismissed
        after = v.screenshot()
        np.testing.assert_array_equal(v.scene(before), v.scene(after))  # still the skater, same frame
        # a FIFO typed in (issue 9): tests/test_session.py::test_a_bad_file_leaves_the_model_with_one_error
        assert v.quit() == 0
    finally:
        v.kill()
    assert "Traceback" not in v.output()


@needs_x
def test_opening_a_good_file_switches_the_model(display, tmp_path):
    from tests.render.models import twisted_pair

    other = tmp_path / "twist.glb"
    twisted_pair(other)
    v = Viewer(display, tmp_path, str(BUNDLED), "--paused")
    try:
        before = v.screenshot()
        v.open_path(other)
        v.wait(lambda: f"opened {other}" in v.output(), 20, "the new model")
        after = v.screenshot()
        assert (np.abs(v.scene(before).astype(int) - v.scene(after).astype(int)).max(axis=2) > 16).mean() > 0.01
        assert v.quit() == 0
    finally:
        v.kill()


@needs_x
def test_a_still_frame_is_drawn_with_msaa_when_moving_frames_are_not(display, tmp_path):
    """--msaa 0 (llvmpipe's default): a paused frame gets 4x all the same, the same pixels as --msaa 4;
    --still-msaa 0 keeps it aliased."""
    scenes = {}
    for name, flags in (("still", ()), ("never", ("--still-msaa", "0")), ("always", ("--msaa", "4"))):
        (tmp_path / name).mkdir()
        v = Viewer(display, tmp_path / name, str(BUNDLED), "--clip", "walk", "--time", "0.2", "--paused",
                   "--msaa", "0", *flags, still_msaa=True)
        try:
            v.settle(5)
            scenes[name] = v.scene(v.screenshot()).astype(int)
            assert v.quit() == 0
        finally:
            v.kill()
    edges = (np.abs(scenes["still"] - scenes["never"]).max(axis=2) > 24).mean()
    assert 0.0005 < edges < 0.05, f"{edges:.4f} of the pixels changed: anti-aliasing touches the edges only"
    assert (np.abs(scenes["still"] - scenes["always"]).max(axis=2) > 4).mean() < 0.0005
