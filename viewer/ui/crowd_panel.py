"""The crowd window's panel and input: per-frame times (pose, draw, panel), the crowd's counts
and its clock; orbit / pan / zoom with the mouse as in the main viewer."""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui, implot

from .controls import orbit


def handle_crowd_input(app):
    """Mouse orbit / pan / zoom; Space pauses, Esc quits, F12 writes a screenshot."""
    io = imgui.get_io()
    if not io.want_capture_mouse:
        orbit(app.camera, max_distance=1e5)  # a crowd spreads further than one character
    if io.want_text_input:
        return
    key = imgui.Key
    if imgui.is_key_pressed(key.escape, False):
        app.window.close()
    if imgui.is_key_pressed(key.space, False):
        app.playing = not app.playing
    if imgui.is_key_pressed(key.f12, False):
        app.screenshot_requested = True
    if imgui.is_key_pressed(key.tab, False):
        app.show_panel = not app.show_panel


def draw_crowd_panel(app):
    """The stats and the few live settings of a crowd."""
    if not app.show_panel:
        return
    s = app.stats
    imgui.set_next_window_pos(imgui.ImVec2(10, 10), imgui.Cond_.first_use_ever)
    imgui.set_next_window_size_constraints(imgui.ImVec2(360 * app.ui_scale, 0), imgui.ImVec2(1e4, 1e4))
    imgui.begin("Crowd", None, imgui.WindowFlags_.always_auto_resize)
    imgui.text(f"{app.crowd.model.path.name}: {app.crowd.count} instances, {app.visible} visible, "
               f"{app.near} full detail")
    imgui.text(f"{app.crowd.animation.backend} kernel, {app.threads} thread(s)")
    imgui.separator()
    imgui.text(f"frame {s.frame_ms:6.2f} ms   {1e3 / max(s.frame_ms, 1e-3):5.1f} fps")
    imgui.text(f"pose  {s.pose_ms:6.3f} ms  (cull + kernel + placement)")
    imgui.text(f"draw  {s.draw_ms:6.2f} ms  (upload, skinning pass, draw)")
    imgui.text(f"panel {s.ui_ms:6.2f} ms")
    history = np.asarray(app.history, np.float32)
    if len(history) > 1 and implot.begin_plot("##times", imgui.ImVec2(-1, 110 * app.ui_scale)):
        implot.setup_axes("", "ms", implot.AxisFlags_.no_tick_labels | implot.AxisFlags_.auto_fit,
                          implot.AxisFlags_.auto_fit)
        implot.plot_line("pose", np.ascontiguousarray(history[:, 0]))
        implot.plot_line("draw", np.ascontiguousarray(history[:, 1]))
        implot.end_plot()
    imgui.separator()
    _, app.playing = imgui.checkbox("playing (Space)", app.playing)
    _, app.speed = imgui.slider_float("speed", app.speed, -2.0, 3.0)
    imgui.text(f"clock {app.clock:8.2f} s")
    _, app.culling = imgui.checkbox("frustum culling", app.culling)
    _, app.lod_pixels = imgui.slider_float("coarse mesh below (px)", app.lod_pixels, 0.0, 600.0)
    imgui.end()
