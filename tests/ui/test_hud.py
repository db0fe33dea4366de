"""Next to f3d and Blender: front / side / top views by key and by the view gizmo, a HUD when
the panel is hidden, the shortcut help (F1 / ?), undo / redo of panel edits."""

from __future__ import annotations

from imgui_bundle import imgui

from tests.xwindow import BUNDLED
from viewer.io import load
from viewer.playback.state import AnimState
from viewer.ui import layout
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


def _ui(monkeypatch, tmp_path, state):
    """The window's whole UI over a session in process (once a window test: every key and click here
    is ImGui's input; keys delivered by X are tests/ui/test_quick_chords.py's and test_controls.py's)."""
    from tests.ui.inprocess_app import HeadlessUi, windowless_app

    app = windowless_app(monkeypatch, tmp_path, load(BUNDLED), state)
    ui = HeadlessUi(app.session, app)
    for _ in range(4):
        ui.frame()  # past the first frames' settling (the undo history's, the layout's)
    return app.session, ui


CTRL = (imgui.Key.left_ctrl, imgui.Key.mod_ctrl)  # as the window's backend queues a Ctrl press
SHIFT = (imgui.Key.left_shift, imgui.Key.mod_shift)


def _chord(ui, mods, k):
    """Modifiers held the way a hand holds them (down over frames of their own), ``k`` pressed between."""
    io = imgui.get_io()
    for m in mods:
        io.add_key_event(m, True)
        ui.frame()
    ui.frame(keys=(k,))
    for m in reversed(mods):
        io.add_key_event(m, False)
        ui.frame()


def test_views_by_key_and_by_gizmo(gui, monkeypatch, tmp_path):
    session, ui = _ui(monkeypatch, tmp_path, AnimState(playing=False))
    key = imgui.Key
    try:
        ui.frame(keys=(key._3,))
        cam = session.snapshot()["camera"]
        assert (cam["yaw"], cam["pitch"]) == (90.0, 0.0)  # from the right
        _chord(ui, CTRL, key._7)
        assert session.snapshot()["camera"]["pitch"] == -89.0  # from below
        ui.frame(keys=(key._1,))
        cam = session.snapshot()["camera"]
        assert (cam["yaw"], cam["pitch"]) == (0.0, 0.0)
        ui.frame()  # the gizmo drawn for the view now
        x0, y0, x1, y1 = layout._rects["gizmo top"]
        ui.click((x0 + x1) / 2, (y0 + y1) / 2)
        assert session.snapshot()["camera"]["pitch"] == 89.0
    finally:
        ui.close()


def test_hud_help_and_undo(gui, monkeypatch, tmp_path):
    from viewer.playback.schedule import play

    session, ui = _ui(monkeypatch, tmp_path, AnimState(actions=play("walk"), time=0.5, playing=False))
    key = imgui.Key
    try:
        assert abs(session.engine.state.shake.amplitude - 0.3) < 1e-6
        session.engine.state.shake.amplitude = 0.6  # as the slider typed into sets it
        ui.frame()
        _chord(ui, CTRL, key.z)
        assert abs(session.snapshot()["state"]["shake"]["amplitude"] - 0.3) < 1e-6
        _chord(ui, CTRL + SHIFT, key.z)
        assert abs(session.snapshot()["state"]["shake"]["amplitude"] - 0.6) < 1e-6
        ui.frame(keys=(key.tab,))
        ui.frame()
        assert "walk  frame 15 / 33" in ui.shown()["hud"]
        ui.frame(keys=(key.f1,))
        ui.frame()
        assert ui.shown()["help"] is True
        ui.frame(keys=(key.escape,))
        ui.frame()
        assert ui.shown()["help"] is False
    finally:
        ui.close()
