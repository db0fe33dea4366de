"""The graph section: the pad's geometry, the walk over a run mid-fade, and the section drawn for real
by Dear ImGui on Xbot: a dragged pad and a moved slider hold the parameters in AnimState.params."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from imgui_bundle import imgui

from tests.conftest import shared_model
from viewer.anim.blend_space import Axis
from viewer.io import load
from viewer.playback.engine import Engine
from viewer.playback.state import AnimState
from viewer.ui import blend_pad

GRAPH = {
    "parameters": {"speed": 0.0, "x": 0.2, "y": 0.0},
    "root": {"type": "machine", "start": "idle", "states": {
        "idle": {"type": "clip", "clip": "idle"},
        "move": {"type": "blend1d", "parameter": "speed", "axis": {"min": 0, "max": 2}, "sync": "markers",
                 "samples": [{"clip": "walk", "at": 1}, {"clip": "run", "at": 2}, {"clip": "idle", "at": 0}]},
        "strafe": {"type": "blend2d", "parameters": ["x", "y"], "axes": [{"min": -1, "max": 1}, {"min": 0, "max": 1}],
                   "samples": [{"clip": "walk", "at": [0, 1]}, {"clip": "run", "at": [1, 0]},
                               {"clip": "idle", "at": [-1, 0]}]}},
        "transitions": [{"from": "idle", "to": "move", "when": [["speed", ">", 0.5]], "duration": 0.5},
                        {"from": "move", "to": "strafe", "when": [["speed", ">", 1.5]], "duration": 0.5}]},
}


def test_pad_maps_parameters_to_pixels_and_back():
    pad = blend_pad.Pad(100.0, 50.0, 200.0, 100.0, (Axis(-1, 1), Axis(0, 2)))
    assert pad.to_screen(-1, 0) == (100.0, 150.0) and pad.to_screen(1, 2) == (300.0, 50.0)
    assert pad.to_params(*pad.to_screen(0.25, 1.5)) == pytest.approx((0.25, 1.5))
    assert pad.to_params(0.0, 999.0) == (-1.0, 0.0)  # held within the axes
    line = blend_pad.Pad(0.0, 0.0, 100.0, 20.0, (Axis(0, 4),))
    assert line.to_screen(1.0) == (25.0, 10.0) and line.to_params(75.0, 3.0) == (3.0,)


@pytest.fixture(scope="module")
def xbot():
    return load(shared_model("gltf/threejs/Xbot.glb"))


def engine_at(xbot, speed):
    return Engine(xbot, AnimState(graph=GRAPH, params={"speed": speed}))


def test_the_walk_finds_blend_spaces_fading_and_the_machine(xbot):
    e = engine_at(xbot, [[0.0, 0.0], [1.0, 2.0]])  # into move at ~0.27 s, into strafe at ~0.77 s
    run = e.graph().player(0.9)
    names = [n for n, _ in blend_pad.blend_players(run)]
    assert names == ["root/strafe", "root/fading 1"]  # move still fading out
    (name, m), = blend_pad.machines(run)
    assert m.current == "strafe" and m.previous == "move" and 0 < m.progress() < 1


def frame(host):
    imgui.new_frame()
    imgui.begin("panel")
    blend_pad.draw_graph(host)
    imgui.end()
    imgui.render()


def host_for(e):
    return SimpleNamespace(state=e.state, graph=e.graph, ui_scale=1.0)


def test_the_section_draws_and_drawing_changes_nothing(gui, xbot):
    for speed in (0.0, 1.2, 1.8):
        e = engine_at(xbot, speed)
        e.state.time = 2.0
        frame(host_for(e))
        assert e.state.params == {"speed": speed}
    frame(SimpleNamespace(state=AnimState(), graph=None, ui_scale=1.0))  # no graph: no section


def test_dragging_the_pad_holds_its_parameters(gui, xbot, monkeypatch):
    e = engine_at(xbot, 1.8)
    e.state.time = 2.0
    host = host_for(e)
    frame(host)  # in strafe now: the 2-D pad is there
    seen = {}
    real_button = imgui.invisible_button

    def button(label, size):
        pos = imgui.get_cursor_screen_pos()
        seen[label] = (pos.x, pos.y, size[0], size[1])
        return real_button(label, size)

    monkeypatch.setattr(imgui, "invisible_button", button)
    monkeypatch.setattr(imgui, "is_item_active", lambda: True)

    def mouse():  # three quarters across, half way up the pad as this frame laid it out
        x, y, w, h = seen["##pad"]
        return imgui.ImVec2(x + 0.75 * w, y + 0.5 * h)

    monkeypatch.setattr(imgui, "get_mouse_pos", mouse)
    frame(host)
    assert e.state.params["x"] == pytest.approx(0.5, abs=1e-6) and e.state.params["y"] == pytest.approx(0.5, abs=1e-6)


def test_a_moved_slider_holds_the_parameter(gui, xbot, monkeypatch):
    e = engine_at(xbot, [[0.0, 0.0], [4.0, 2.0]])
    e.state.time = 1.0
    real = imgui.slider_float
    monkeypatch.setattr(imgui, "slider_float", lambda label, v, lo, hi, fmt="%.3f":
                        (True, 0.9) if label.startswith("speed") else real(label, v, lo, hi, fmt))
    frame(host_for(e))
    assert e.state.params["speed"] == 0.9


def test_the_leaders_markers_for_the_timeline(xbot):
    e = Engine(xbot, AnimState(graph={"root": GRAPH["root"]["states"]["move"]}, params={"speed": 1.3}))
    host = host_for(e)
    walk, run = xbot.clip("walk"), xbot.clip("run")
    marks = blend_pad.leader_markers(host, walk)  # walk leads at 1.3 (0.7 against run's 0.3)
    assert [label for _, label in marks] == ["left", "right"]
    assert marks == sorted(e.graph().markers_of(walk, None))
    assert blend_pad.leader_markers(host, run) == []  # a follower's own markers are not where feet land


def test_the_panel_draws_the_section_and_the_timeline_the_blended_feet(gui, xbot):
    from tests.ui.test_panel import fake_app, frames
    from viewer.ui import layout
    from viewer.ui.timeline import TimelineView, draw_timeline

    layout.enable(True)
    try:
        app = fake_app(xbot, AnimState(graph={"root": GRAPH["root"]["states"]["move"]}, params={"speed": 1.3}))
        frames(app, 2)
        assert layout.rect("graph") is not None  # the section's header, drawn by the panel through Host.graph
        assert app.state.params == {"speed": 1.3}
        imgui.new_frame()
        draw_timeline(app, TimelineView(), (0.0, 0.0, 1280.0, 720.0), 1.0)
        imgui.render()
        assert layout._shown["timeline sync markers"] == 2  # walk leads: its left and right markers
    finally:
        layout.enable(False)
