"""Next to f3d and Blender: front / side / top views by key and by the view gizmo, a HUD when
the panel is hidden, the shortcut help (F1 / ?), undo / redo of panel edits."""

from __future__ import annotations

from tests.xwindow import BUNDLED, Viewer, needs_x
from viewer.playback.state import AnimState
from viewer.ui.undo import History
from viewer.view_state import ViewState


def test_a_drag_is_one_step_and_the_clock_is_no_edit():
    st, view, h = AnimState(), ViewState(), History()
    for _ in range(4):
        h.after_frame(st, view, editing=False)
    for v in (0.31, 0.4, 0.5):  # one drag over three frames
        st.shake.amplitude = v
        h.after_frame(st, view, editing=True)
    h.after_frame(st, view, editing=False)
    st.time, st.playing = 5.0, False
    h.after_frame(st, view, editing=False)
    view.skeleton = True
    h.after_frame(st, view, editing=False)
    assert len(h.undo_stack) == 2
    assert h.undo(st, view) and not view.skeleton and st.shake.amplitude == 0.5
    assert h.undo(st, view) and st.shake.amplitude == 0.3 and st.time == 5.0
    assert not h.undo(st, view)
    assert h.redo(st, view) and h.redo(st, view) and st.shake.amplitude == 0.5 and view.skeleton


@needs_x
def test_views_by_key_and_by_gizmo(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--paused")
    try:
        v.xdo("key", "3")
        cam = v.state()["camera"]
        assert (cam["yaw"], cam["pitch"]) == (90.0, 0.0)  # from the right
        v.chord("ctrl", "7")
        assert v.state()["camera"]["pitch"] == -89.0  # from below
        v.xdo("key", "1")
        assert (v.state()["camera"]["yaw"], v.state()["camera"]["pitch"]) == (0.0, 0.0)
        v.click("gizmo top")
        assert v.state()["camera"]["pitch"] == 89.0
        assert v.quit() == 0
    finally:
        v.kill()


@needs_x
def test_hud_help_and_undo(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--clip", "walk", "--time", "0.5", "--paused")
    try:
        v.type_into_slider("amplitude", "0.6")
        v.chord("ctrl", "z")
        assert abs(v.state()["state"]["shake"]["amplitude"] - 0.3) < 1e-6
        v.xdo("keydown", "ctrl")  # each modifier down over frames of its own, as a hand presses them
        v.xdo("keydown", "shift")
        v.xdo("key", "z")
        v.xdo("keyup", "shift")
        v.xdo("keyup", "ctrl")
        assert abs(v.state()["state"]["shake"]["amplitude"] - 0.6) < 1e-6
        v.xdo("key", "Tab")
        assert "walk  frame 15 / 33" in v.layout()["__shown__"]["hud"]
        v.xdo("key", "F1")
        assert v.layout()["__shown__"]["help"] is True
        v.xdo("key", "Escape")
        v.wait(lambda: v.layout()["__shown__"]["help"] is False, 5, "the help to close")
        assert v.quit() == 0
    finally:
        v.kill()
