"""Mouse and keyboard: orbit / pan / zoom and the shortcuts, read from ImGui's input state.

Who owns a key is decided in one place (``shortcuts_allowed``): while a widget is
being edited (a slider dragged, a field typed into, a dropdown open) every key is
the widget's; otherwise the keys are the shortcuts', and the panel's windows take
no keyboard navigation (``NO_NAV``), so Space or an arrow never nudges a slider
the user is not editing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from imgui_bundle import imgui

# The panel's windows: mouse only, no keyboard navigation or tabbing through widgets.
NO_NAV = imgui.WindowFlags_.no_nav_inputs


@dataclass(frozen=True)
class Shortcut:
    keys: str  # as shown in the help overlay and the menus
    does: str


# The one list of shortcuts: the help overlay (F1) shows it, handle_shortcuts implements it.
SHORTCUTS = [
    Shortcut("Space", "play / pause"),
    Shortcut("Left / Right", "previous / next key (pauses)"),
    Shortcut("Home / End", "the loop range's in / out frame (the clip's ends without one)"),
    Shortcut("I / O", "set the loop range's in / out at the playhead"),
    Shortcut("T", "hide / show the timeline"),
    Shortcut("F", "frame the current pose"),
    Shortcut("R", "reset the camera"),
    Shortcut("1 / 3 / 7", "front / side (right) / top view; Ctrl: back / left / bottom"),
    Shortcut("S / W / G", "skeleton / wireframe / ground grid"),
    Shortcut("C", "compare: baked | shake only | both"),
    Shortcut("Tab", "hide / show the panel (a HUD shows clip, frame, fps)"),
    Shortcut("Ctrl+Z / Ctrl+Shift+Z", "undo / redo a panel edit"),
    Shortcut("Ctrl+O", "open a model"),
    Shortcut("F12", "screenshot to the screenshot folder"),
    Shortcut("F1 or ?", "this help"),
    Shortcut("Esc", "close a dropdown or this help, cancel an edit"),
    Shortcut("Ctrl+Q", "quit (the session is kept for the next start)"),
    Shortcut("mouse", "left drag orbit, right / middle drag pan, wheel zoom, click a joint to select it"),
]


def handle_input(host, requests):
    handle_mouse(host)
    if not imgui.get_io().want_text_input:  # keys no widget uses, even while a dropdown is open
        requests.screenshot |= _pressed(imgui.Key.f12)
    if shortcuts_allowed():
        handle_shortcuts(host, requests)


def handle_mouse(host):
    if not imgui.get_io().want_capture_mouse:
        orbit(host.camera)


def orbit(cam, max_distance: float = 1e4) -> None:
    """Left drag orbits, right or middle drag pans, the wheel zooms ``cam`` (an OrbitCamera)."""
    io = imgui.get_io()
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
        cam.distance = float(np.clip(cam.distance * (0.9 ** io.mouse_wheel), 1e-3, max_distance))
        cam.near, cam.far = cam.distance * 0.01, cam.distance * 20


def editing() -> bool:
    """A widget is being edited now (a drag in progress, a field with the keyboard)."""
    return imgui.is_any_item_active() or imgui.get_io().want_text_input


def shortcuts_allowed() -> bool:
    """No shortcut while a widget is being edited: the keys are the widget's."""
    io = imgui.get_io()
    if io.want_text_input or imgui.is_any_item_active():
        return False
    return not imgui.is_popup_open("", imgui.PopupFlags_.any_popup_id)


_covered: dict[str, bool] = {}  # per owner of Esc: a dropdown or an edit was over it last frame


def escape_for(owner: str) -> bool:
    """Esc pressed and meant for ``owner`` (a dialog, the help): not while a dropdown is open over it
    or a field is edited, nor on the frame after, since ImGui closes that dropdown (or ends that edit)
    with the same press before the owner looks. Call it inside the owner's window, after its widgets."""
    was = _covered.get(owner, False)
    _covered[owner] = imgui.is_popup_open("", imgui.PopupFlags_.any_popup_id) or imgui.is_any_item_active()
    return imgui.is_key_pressed(imgui.Key.escape, False) and not was and not _covered[owner]


def _pressed(k) -> bool:
    return imgui.is_key_pressed(k, False)


def _ctrl_key(host, name: str, k, shift: bool | None = None) -> bool:
    """Ctrl+``name`` (with Shift or not, or either) pressed this frame: from the window's presses where
    the host has them (a 12 ms tap's Ctrl is gone from ImGui's state by the frame its key arrives),
    else from ImGui's."""
    if host.chords is not None:
        return any(c[0] == name and c[1] and (shift is None or c[2] == shift) for c in host.chords)
    io = imgui.get_io()
    return io.key_ctrl and _pressed(k) and (shift is None or io.key_shift == shift)


def handle_shortcuts(host, requests):
    io, key = imgui.get_io(), imgui.Key
    view, st = host.view, host.state
    chorded = [c for c in host.chords or () if c[1]]  # presses made with Ctrl held
    ctrl, shift = io.key_ctrl or bool(chorded), io.key_shift or any(c[2] for c in chorded)
    requests.quit |= _ctrl_key(host, "q", key.q)
    requests.open_dialog |= _ctrl_key(host, "o", key.o)
    requests.undo |= _ctrl_key(host, "z", key.z, shift=False)
    requests.redo |= _ctrl_key(host, "z", key.z, shift=True) or _ctrl_key(host, "y", key.y)
    requests.help |= _pressed(key.f1) or (shift and _pressed(key.slash))
    if ctrl or io.key_alt:
        _views(requests, ctrl)
        return
    requests.frame_camera |= _pressed(key.f)
    requests.reset_camera |= _pressed(key.r)
    _views(requests, False)
    if _pressed(key.space):
        st.playing = not st.playing
    toggles = {key.tab: "show_panel", key.s: "skeleton", key.w: "wireframe", key.g: "grid", key.c: "compare",
               key.t: "show_timeline"}
    for k, name in toggles.items():
        if _pressed(k):
            setattr(view, name, not getattr(view, name))
    if imgui.is_key_pressed(key.right_arrow):
        host.step_key(+1)
    if imgui.is_key_pressed(key.left_arrow):
        host.step_key(-1)
    requests.range_edge = -1 if _pressed(key.home) else (+1 if _pressed(key.end) else requests.range_edge)
    if _pressed(key.i) or _pressed(key.o):
        from .timeline import set_range_edge

        set_range_edge(host, "in" if _pressed(key.i) else "out")


def _views(requests, opposite: bool):
    key = imgui.Key
    for names, view in (((key._1, key.keypad1), "front"), ((key._3, key.keypad3), "right"),
                        ((key._7, key.keypad7), "top")):
        if any(_pressed(k) for k in names):
            requests.view_axis = {"front": "back", "right": "left", "top": "bottom"}[view] if opposite else view


def clicked() -> bool:
    return imgui.is_mouse_clicked(imgui.MouseButton_.left)
