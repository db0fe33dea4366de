"""The crowd window's panel and input (ui.crowd_panel) in process: they see a ui.host.CrowdHost (not the
whole CrowdApp), edit its CrowdView and quit through its one callable."""

from __future__ import annotations

from collections import deque
from types import SimpleNamespace

from imgui_bundle import imgui

from viewer.render.camera import OrbitCamera
from viewer.ui.crowd_panel import draw_crowd_panel, handle_crowd_input
from viewer.ui.host import CrowdHost
from viewer.view_state import CrowdView


def _frame(host, keys=()):
    io = imgui.get_io()
    for key in keys:
        io.add_key_event(key, True)
    imgui.new_frame()
    handle_crowd_input(host)
    draw_crowd_panel(host)
    imgui.render()
    for key in keys:
        io.add_key_event(key, False)


def test_the_crowd_panel_edits_its_view_and_quits_through_the_host(gui, monkeypatch):
    quits = []
    stats = SimpleNamespace(frame_ms=2.0, pose_ms=0.1, draw_ms=1.0, ui_ms=0.5)
    host = CrowdHost(view=CrowdView(clock=3.0, lod_pixels=40.0), camera=OrbitCamera(), stats=stats,
                     history=deque([(0.1, 1.0), (0.2, 1.1)]), quit=lambda: quits.append(1),
                     title="skater.glb: 30 instances, 12 visible, 4 full detail", kernel="numba kernel, 2 thread(s)")
    texts = []
    real_text = imgui.text
    monkeypatch.setattr(imgui, "text", lambda t: (texts.append(t), real_text(t))[1])
    _frame(host)
    assert host.title in texts and host.kernel in texts and "clock     3.00 s" in texts
    _frame(host, keys=(imgui.Key.space,))
    assert not host.view.playing
    _frame(host, keys=(imgui.Key.f12,))
    assert host.view.screenshot
    _frame(host, keys=(imgui.Key.escape,))
    assert quits == [1]
    _frame(host, keys=(imgui.Key.tab,))
    assert not host.view.show_panel
    texts.clear()
    _frame(host)
    assert texts == []  # the panel hidden
