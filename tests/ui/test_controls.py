"""Who owns a key (ui.controls): shortcuts never reach a widget the user is not editing,
and a widget being edited gets every key. Driven in a real window with xdotool."""

from __future__ import annotations

from tests.xwindow import BUNDLED, Viewer, needs_x


@needs_x
def test_space_and_arrows_after_a_slider_drive_playback_not_the_slider(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--clip", "walk", "--paused", "--shake", "arm-shake")
    try:
        v.click("amplitude")  # the user sets a value with the mouse; the slider keeps ImGui's focus
        tuned = v.state()["state"]["shake"]["amplitude"]
        t0 = v.state()["state"]["time"]
        for key in ("space", "space", "Right", "Right", "Right", "Left", "Up", "Down"):
            v.xdo("key", key)
        s = v.state()["state"]
        assert s["shake"]["amplitude"] == tuned, "a key changed the slider the user had left"
        assert not s["playing"], "Space twice: paused again"
        assert s["time"] != t0, "the arrows stepped keys"
        v.xdo("key", "space")
        assert v.state()["state"]["playing"]
        assert v.quit() == 0
    finally:
        v.kill()


@needs_x
def test_typing_into_a_field_never_fires_a_shortcut(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--paused")
    try:
        v.click("open path")
        v.xdo("type", "s w g c")
        v.xdo("key", "space")
        s = v.state()
        assert not s["view"]["skeleton"] and not s["view"]["wireframe"] and not s["view"]["compare"]
        assert s["view"]["grid"] and not s["state"]["playing"]
        v.xdo("key", "Escape")  # cancels the edit; the window stays
        assert v.state()["panel"]["open_text"] == "", "Esc did not cancel the edit"
        v.xdo("key", "s")  # and now the shortcut is the app's again
        assert v.state()["view"]["skeleton"]
        assert v.proc.poll() is None
        assert v.quit() == 0
    finally:
        v.kill()
