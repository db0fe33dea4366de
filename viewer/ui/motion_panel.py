"""The panel's Motion section: load motion... (another file retargeted onto this character), the bone
map it used, root motion, foot locking, look-at and camera follow. Edits the AnimState's
MotionSettings; a motion path is handed to the session as ``Requests.load_motion``. The look-at target is
also a dot in the viewport the mouse drags (``look_target_handle``)."""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui

from ..playback import schedule
from ..playback.state import ROOT_MOTIONS
from . import layout, sections
from .retarget_workspace import open_for

_MEMORY = {"path": "", "look": [0.0, 1.6, 2.0]}


def forget_motion_path() -> None:
    """Another model opened: the field's path was retargeted onto the last one."""
    _MEMORY["path"] = ""


def draw_motion(host, requests) -> None:
    st, model = host.state, host.model
    opened = sections.header("Motion (retarget, root motion, IK)")
    layout.mark("header Motion (retarget, root motion, IK)")
    if not opened:
        return
    changed, _MEMORY["path"] = imgui.input_text("load motion...", _MEMORY["path"],
                                                imgui.InputTextFlags_.enter_returns_true)
    if changed and _MEMORY["path"].strip():
        requests.load_motion = _MEMORY["path"].strip()
    m = st.motion
    idx = ROOT_MOTIONS.index(m.root_motion) if m.root_motion in ROOT_MOTIONS else 0
    ch, idx = imgui.combo("root motion", idx, list(ROOT_MOTIONS))
    if ch:
        m.root_motion = ROOT_MOTIONS[idx]
    _, m.foot_lock = imgui.slider_float("foot lock", m.foot_lock, 0.0, 1.0)
    _, m.follow = imgui.checkbox("camera follows", m.follow)
    on, look = imgui.checkbox("look at", m.look_at is not None)
    if on:
        _, _MEMORY["look"] = imgui.drag_float3("target", _MEMORY["look"], 0.02)
        _, m.look_weight = imgui.slider_float("look weight", m.look_weight, 0.0, 1.0)
    m.look_at = tuple(_MEMORY["look"]) if look else None
    for name, (source, bm) in model.source.get("bone_maps", {}).items():
        node_open = imgui.tree_node(f"{name}: {len(bm.pairs)} joints mapped")
        layout.mark(f"motion {name}")
        if node_open:
            if imgui.button(f"play {name}"):
                st.actions = schedule.play(name)
            imgui.same_line()
            if imgui.button("retarget workspace..."):
                open_for(name)
                st.actions = schedule.play(name)
            layout.mark(f"workspace {name}")
            sn, tn = source.skeleton.names, model.skeleton.names
            for t, s in sorted(bm.pairs.items()):
                imgui.text(f"{tn[t]} <- {sn[s]}  {bm.slot[t]} {bm.confidence[t]:.2f}")
            imgui.tree_pop()


def screen_to_world(view_proj: np.ndarray, viewport, x: float, y: float, like: np.ndarray) -> np.ndarray:
    """The world point under window pixel (x, y) at the depth of world point ``like`` (the inverse of
    overlay.project along one view ray)."""
    clip = view_proj @ np.append(like, 1.0)
    depth = clip[2] / clip[3]
    x0, y0, vw, vh = viewport
    ndc = np.array([(x - x0) / vw * 2.0 - 1.0, 1.0 - (y - y0) / vh * 2.0, depth, 1.0])
    p = np.linalg.inv(view_proj) @ ndc
    return p[:3] / p[3]


def look_target_handle(state, view_proj: np.ndarray, viewport, radius: float = 9.0) -> None:
    """The look-at target as a dot in the viewport that the mouse drags (in the plane facing the
    camera). A tiny ImGui window under it takes the mouse, so the drag does not orbit the camera."""
    from .overlay import project

    m = state.motion
    if m.look_at is None:
        return
    target = np.asarray(m.look_at, np.float64)
    x, y = project(view_proj, target[None], viewport)[0]
    if not (np.isfinite(x) and np.isfinite(y)):
        return
    imgui.set_next_window_pos((float(x - radius), float(y - radius)))
    imgui.set_next_window_size((2 * radius, 2 * radius))
    flags = (imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.no_background | imgui.WindowFlags_.no_move
             | imgui.WindowFlags_.no_saved_settings | imgui.WindowFlags_.no_scroll_with_mouse)
    imgui.push_style_var(imgui.StyleVar_.window_padding, (0.0, 0.0))
    imgui.begin("##look target", None, flags)
    imgui.invisible_button("##look drag", (2 * radius, 2 * radius))
    if imgui.is_item_active() and imgui.is_mouse_dragging(imgui.MouseButton_.left):
        mouse = imgui.get_mouse_pos()
        m.look_at = tuple(float(v) for v in screen_to_world(view_proj, viewport, mouse.x, mouse.y, target))
        _MEMORY["look"] = list(m.look_at)
    hot = imgui.is_item_hovered() or imgui.is_item_active()
    imgui.get_foreground_draw_list().add_circle_filled(
        (float(x), float(y)), radius * (0.8 if hot else 0.6), imgui.get_color_u32((0.3, 0.9, 1.0, 0.9)))
    if hot:
        imgui.set_tooltip("look-at target: drag")
    imgui.end()
    imgui.pop_style_var()
