"""Who owns a key (ui.controls): shortcuts never reach a widget the user is not editing,
and a widget being edited gets every key. Driven in a real window with xdotool (one for both)."""

from __future__ import annotations

import pytest

from tests.xwindow import BUNDLED, Viewer, needs_x


@pytest.fixture(scope="module")
def window(display, tmp_path_factory):
    """One window for both checks (keys delivered by X while ImGui holds a widget's focus), in order."""
    v = Viewer(display, tmp_path_factory.mktemp("controls"), str(BUNDLED), "--clip", "walk", "--paused",
               "--shake", "arm-shake")
    try:
        yield v
        assert v.quit() == 0
    finally:
        v.kill()


@needs_x
def test_space_and_arrows_after_a_slider_drive_playback_not_the_slider(window):
    v = window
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


@needs_x
def test_typing_into_a_field_never_fires_a_shortcut(window):
    v = window
    if v.state()["state"]["playing"]:  # as the test before left it: paused, as --paused starts
        v.xdo("key", "space")
    assert not v.state()["state"]["playing"]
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
