"""The panel's Motion section: load motion... (another file retargeted onto this character), the bone
map it used, root motion, foot locking, look-at and camera follow. Edits the AnimState's
MotionSettings; a motion path is handed to the app as ``actions.load_motion``."""

from __future__ import annotations

from imgui_bundle import imgui

from ..playback import schedule
from ..playback.state import ROOT_MOTIONS

_MEMORY = {"path": "", "look": [0.0, 1.6, 2.0]}


def draw_motion(host, actions) -> None:
    st, model = host.state, host.model
    if not imgui.collapsing_header("Motion (retarget, root motion, IK)"):
        return
    changed, _MEMORY["path"] = imgui.input_text("load motion...", _MEMORY["path"],
                                                imgui.InputTextFlags_.enter_returns_true)
    if changed and _MEMORY["path"].strip():
        actions.load_motion = _MEMORY["path"].strip()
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
        if imgui.tree_node(f"{name}: {len(bm.pairs)} joints mapped"):
            if imgui.button(f"play {name}"):
                st.actions = schedule.play(name)
            sn, tn = source.skeleton.names, model.skeleton.names
            for t, s in sorted(bm.pairs.items()):
                imgui.text(f"{tn[t]} <- {sn[s]}  {bm.slot[t]} {bm.confidence[t]:.2f}")
            imgui.tree_pop()
