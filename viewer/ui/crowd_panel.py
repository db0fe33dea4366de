"""The crowd window's panel and input: per-frame times (pose, draw, panel), the crowd's counts
and its clock; orbit / pan / zoom with the mouse as in the main viewer."""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui, implot

from .controls import orbit
from .host import CrowdHost


def handle_crowd_input(host: CrowdHost):
    """Mouse orbit / pan / zoom; Space pauses, Esc quits, F12 writes a screenshot."""
    io = imgui.get_io()
    if not io.want_capture_mouse:
        orbit(host.camera, max_distance=1e5)  # a crowd spreads further than one character
    if io.want_text_input:
        return
    key, view = imgui.Key, host.view
    if imgui.is_key_pressed(key.escape, False):
        host.quit()
    if imgui.is_key_pressed(key.space, False):
        view.playing = not view.playing
    if imgui.is_key_pressed(key.f12, False):
        view.screenshot = True
    if imgui.is_key_pressed(key.tab, False):
        view.show_panel = not view.show_panel


def draw_crowd_panel(host: CrowdHost):
    """The stats and the few live settings of a crowd."""
    view = host.view
    if not view.show_panel:
        return
    s = host.stats
    imgui.set_next_window_pos(imgui.ImVec2(10, 10), imgui.Cond_.first_use_ever)
    imgui.set_next_window_size_constraints(imgui.ImVec2(360 * host.ui_scale, 0), imgui.ImVec2(1e4, 1e4))
    imgui.begin("Crowd", None, imgui.WindowFlags_.always_auto_resize)
    imgui.text(host.title)
    imgui.text(host.kernel)
    imgui.separator()
    imgui.text(f"frame {s.frame_ms:6.2f} ms   {1e3 / max(s.frame_ms, 1e-3):5.1f} fps")
    imgui.text(f"pose  {s.pose_ms:6.3f} ms  (cull + kernel + placement)")
    imgui.text(f"draw  {s.draw_ms:6.2f} ms  (upload, skinning pass, draw)")
    imgui.text(f"panel {s.ui_ms:6.2f} ms")
    history = np.asarray(host.history, np.float32)
    if len(history) > 1 and implot.begin_plot("##times", imgui.ImVec2(-1, 110 * host.ui_scale)):
        implot.setup_axes("", "ms", implot.AxisFlags_.no_tick_labels | implot.AxisFlags_.auto_fit,
                          implot.AxisFlags_.auto_fit)
        implot.plot_line("pose", np.ascontiguousarray(history[:, 0]))
        implot.plot_line("draw", np.ascontiguousarray(history[:, 1]))
        implot.end_plot()
    imgui.separator()
    _, view.playing = imgui.checkbox("playing (Space)", view.playing)
    _, view.speed = imgui.slider_float("speed", view.speed, -2.0, 3.0)
    imgui.text(f"clock {view.clock:8.2f} s")
    _, view.culling = imgui.checkbox("frustum culling", view.culling)
    _, view.lod_pixels = imgui.slider_float("coarse mesh below (px)", view.lod_pixels, 0.0, 600.0)
    imgui.end()
