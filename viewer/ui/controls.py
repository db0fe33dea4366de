"""Mouse and keyboard: orbit / pan / zoom and the shortcuts, read from ImGui's input state
(so the panel gets first claim on every event)."""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui


def handle_input(host, actions):
    io = imgui.get_io()
    if not io.want_capture_mouse:
        cam = host.camera
        if imgui.is_mouse_dragging(imgui.MouseButton_.left):
            d = io.mouse_delta
            cam.yaw -= d.x * 0.4
            cam.pitch = float(np.clip(cam.pitch + d.y * 0.4, -89.0, 89.0))
        if imgui.is_mouse_dragging(imgui.MouseButton_.right) or imgui.is_mouse_dragging(imgui.MouseButton_.middle):
            d = io.mouse_delta
            view = cam.view()
            right, up = view[0, :3], view[1, :3]
            k = cam.distance * 0.0015
            cam.target = cam.target - right * d.x * k + up * d.y * k
        if io.mouse_wheel:
            cam.distance = float(np.clip(cam.distance * (0.9 ** io.mouse_wheel), 1e-3, 1e4))
            cam.near, cam.far = cam.distance * 0.01, cam.distance * 20
    key = imgui.Key
    if io.want_text_input:  # typing into a field: the keys are the field's
        return
    view, st = host.view, host.state
    # Global shortcuts even while the panel has keyboard navigation focus.
    pressed = {k: imgui.is_key_pressed(k, False) for k in (key.escape, key.f12, key.f, key.r, key.space, key.tab,
                                                            key.s, key.w, key.g, key.c, key.o)}
    actions.quit |= pressed[key.escape]
    actions.screenshot |= pressed[key.f12]
    actions.frame_camera |= pressed[key.f]
    actions.reset_camera |= pressed[key.r]
    actions.open_dialog |= io.key_ctrl and pressed[key.o]
    if pressed[key.space]:
        st.playing = not st.playing
    toggles = {key.tab: "show_panel", key.s: "skeleton", key.w: "wireframe", key.g: "grid", key.c: "compare"}
    for k, name in toggles.items():
        if pressed[k]:
            setattr(view, name, not getattr(view, name))
    if imgui.is_key_pressed(key.right_arrow):
        host.step_key(+1)
    if imgui.is_key_pressed(key.left_arrow):
        host.step_key(-1)


def clicked() -> bool:
    return imgui.is_mouse_clicked(imgui.MouseButton_.left)
