"""The ImGui panel: every playback, mixing, procedural and view parameter, edited in place.

It sees the application only through a ui.host.Host: it edits the AnimState and
the ViewState, builds mixer schedules with playback.schedule, and asks for
for what it cannot do itself through a declared ui.requests.Requests (open a file, take a
screenshot); it holds no animation logic and makes no GL calls.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from imgui_bundle import imgui

from ..playback import schedule
from ..playback.state import Trigger, preset_names, shake_from_preset
from . import layout, motion_paths, sections, timebase
from .blend_pad import draw_graph
from .bones import bone_mask
from .controls import NO_NAV
from .host import Host
from .look_controls import look_controls
from .morph_panel import draw_morphs
from .playblast import draw_playblast
from .requests import PanelMemory, Requests
from .retarget_workspace import draw_workspace
from .tips import TIPS

INTERPS = ["auto", "nearest", "linear", "cubic"]
MODES = ["loop", "once", "pingpong"]
PANEL_WIDTH = 380
HEAT_MAP_HINT = "the heat map needs a bone: click a joint in the view (skeleton on, S) or pick one under Bones"


def _clip_names(model) -> list[str]:
    return [c.name for c in model.clips]


MISSING_TIPS: set[str] = set()  # parameters drawn without a tooltip (tests/ui/test_tips.py)


def _tip(label: str, mark: str | None = None):
    """Mark the last widget for the tests and give it its tooltip (ui.tips)."""
    layout.mark(mark or label)
    text = TIPS.get(label)
    if text is None:
        MISSING_TIPS.add(label)
    else:
        imgui.set_item_tooltip(text)


def _combo(label: str, current: int, items: list[str]) -> tuple[bool, int]:
    if not items:
        imgui.text_disabled(f"{label}: none")
        return False, 0
    changed, value = imgui.combo(label, min(max(current, 0), len(items) - 1), items)
    _tip(label)
    return changed, value


def _slider(label: str, value: float, lo: float, hi: float, fmt: str = "%.3f") -> tuple[bool, float]:
    changed, v = imgui.slider_float(label, float(value), lo, hi, fmt)
    _tip(label)
    return changed, v


def _check(label: str, value: bool) -> tuple[bool, bool]:
    changed, v = imgui.checkbox(label, bool(value))
    _tip(label)
    return changed, v


def _header(label: str, default_open: bool = False) -> bool:
    opened = sections.header(label, default_open)  # open or not as the last session left it
    layout.mark(f"header {label}")
    return opened


def _button(label: str) -> bool:
    pressed = imgui.button(label)
    layout.mark(label)
    return pressed


def _menu_item(label: str, shortcut: str = "", selected: bool = False, enabled: bool = True) -> tuple[bool, bool]:
    clicked, value = imgui.menu_item(label, shortcut, selected, enabled)
    layout.mark(f"menu {label}")
    return clicked, value


def _begin_menu(label: str, enabled: bool = True) -> bool:
    opened = imgui.begin_menu(label, enabled)
    layout.mark(f"menu {label}")
    return opened


def draw_menu(host: Host, requests: Requests):
    view = host.view
    if imgui.begin_main_menu_bar():
        view.menu_height = imgui.get_window_height()
        if _begin_menu("File"):
            if _menu_item("Open...", "Ctrl+O")[0]:
                requests.open_dialog = True
            if _menu_item("Open in the window...")[0]:
                requests.open_browser = True
            if _begin_menu("Recent", bool(view.recent_files)):
                for path in view.recent_files:
                    if imgui.menu_item(path, "", False)[0]:
                        requests.open_path = path
                imgui.end_menu()
            if _menu_item("Screenshot", "F12")[0]:
                requests.screenshot = True
            if _menu_item("Reset to defaults")[0]:
                requests.reset_defaults = True
            imgui.separator()
            if _menu_item("Quit", "Ctrl+Q")[0]:
                requests.quit = True
            imgui.end_menu()
        if _begin_menu("View"):
            _view_menu(view, requests)
            imgui.end_menu()
        imgui.end_main_menu_bar()


def _view_menu(view, requests: Requests):
    view.show_panel = _menu_item("Panel", "Tab", view.show_panel)[1]
    view.show_timeline = _menu_item("Timeline", "T", view.show_timeline)[1]
    view.skeleton = _menu_item("Skeleton", "S", view.skeleton)[1]
    view.wireframe = _menu_item("Wireframe", "W", view.wireframe)[1]
    view.grid = _menu_item("Ground grid", "G", view.grid)[1]
    view.compare = _menu_item("Compare baked / procedural / both", "C", view.compare)[1]
    if _menu_item("Frame the pose", "F")[0]:
        requests.frame_camera = True
    if _menu_item("Reset camera", "R")[0]:
        requests.reset_camera = True


def draw_panel(host: Host, requests: Requests, mem: PanelMemory):
    view, model = host.view, host.model
    if not view.show_panel:
        return
    _begin_panel(view, host.ui_scale)
    imgui.push_item_width(-150 * host.ui_scale)
    imgui.text(f"{model.path.name}: {model.skeleton.joint_count} joints, "
               f"{sum(m.vertex_count for m in model.meshes)} vertices")
    changed, mem.open_text = imgui.input_text("open path", mem.open_text,
                                              imgui.InputTextFlags_.enter_returns_true)
    layout.mark("open path")
    if changed and mem.open_text.strip():
        requests.open_path = mem.open_text.strip()
    _up_axis(host, requests)
    _playback(host)
    draw_morphs(host)
    draw_graph(host)  # blend spaces and state machines (ui/blend_pad.py), with a graph only
    _mixer(host, mem)
    _shake(host, requests, mem)
    _secondary(host)
    __import__("viewer.ui.motion_panel", fromlist=["draw_motion"]).draw_motion(host, requests)
    _view_options(host)
    draw_playblast(host, requests)
    _bones(host)
    from .plots import draw_plots

    draw_plots(host)
    _stats(host)
    imgui.pop_item_width()
    imgui.end()
    draw_workspace(host, requests)  # its own window, when a motion's workspace is open


UP_AXES = ["auto", "y", "z", "x"]


def _up_axis(host: Host, requests: Requests):
    """--up for the open model: changing it reloads the file turned that way."""
    current = host.up_axis
    changed, idx = _combo("up axis", UP_AXES.index(current) if current in UP_AXES else 0, UP_AXES)
    imgui.same_line()
    imgui.text_disabled(f"now {host.model.source.get('up', 'Y')}")
    if changed:
        requests.up_axis = UP_AXES[idx]


def _begin_panel(view, scale: float):
    """The panel: a column between the menu bar and the timeline; drag its right edge to resize."""
    display = imgui.get_io().display_size
    top = view.menu_height
    height = display.y - top - (view.timeline_height if view.show_timeline else 0.0)
    imgui.set_next_window_pos((0, top), imgui.Cond_.always)
    width = view.panel_width or PANEL_WIDTH * scale
    imgui.set_next_window_size((width, height), imgui.Cond_.appearing if view.panel_width else imgui.Cond_.always)
    imgui.set_next_window_size_constraints((240 * scale, height), (max(display.x * 0.7, 260 * scale), height))
    flags = imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_collapse | imgui.WindowFlags_.no_title_bar | NO_NAV
    imgui.begin("viewer", None, flags)
    view.panel_width = imgui.get_window_width()
    layout.put("panel", imgui.get_window_pos(), (imgui.get_window_pos().x + view.panel_width,
                                                 imgui.get_window_pos().y + imgui.get_window_height()))


def _playback(host: Host):
    st, model = host.state, host.model
    if not _header("Playback", True):
        return
    names = _clip_names(model)
    current = host.current()
    idx = model.clips.index(current.clip) if current is not None else 0
    changed, idx = _combo("clip", idx, names)
    layout.show("clip", names[idx] if names and current is not None else None)
    if changed:  # play this clip alone from here (layers stay)
        _play_clip(host, idx)
    _clip_list(host, idx if current is not None else None)
    if _button("Pause" if st.playing else "Play"):
        st.playing = not st.playing
    imgui.same_line()
    if _button("<|"):
        host.step_key(-1)
    imgui.same_line()
    if _button("|>"):
        host.step_key(+1)
    imgui.same_line()
    _clock_text(current, st.time)
    changed, st.speed = _slider("playback speed", st.speed, -2.0, 2.0, "%.2f x")
    for i, mode in enumerate(MODES):
        if i:
            imgui.same_line()
        if imgui.radio_button(mode, st.mode == mode):
            st.mode = mode
        _tip(mode)
    if current is not None:
        clip = current.clip
        length = max(clip.duration, 1e-6)
        shown = current.time_at(st.time)
        changed, value = _slider("time", shown, clip.start, length, "%.3f s")
        _key_ticks(clip, length)
        if changed:  # the same shift on the playback time, whatever the action's mapping
            host.seek(st.time + (value - shown) / (current.speed or 1.0))
    imgui.text("keys")
    imgui.same_line()
    for i, name in enumerate(INTERPS):
        if i:
            imgui.same_line()
        if imgui.radio_button(name, st.interp == name):
            st.interp = name
        _tip(f"interp {name}")


def _play_clip(host: Host, idx: int):
    st = host.state
    st.actions = schedule.play(str(idx)) + schedule.layer_actions(st.actions)
    host.seek(st.time)


def _clip_list(host: Host, playing: int | None):
    """Every clip with its length, frames, rate and keys; a click plays it."""
    clips = host.model.clips
    if not clips:
        return
    opened = imgui.tree_node(f"clips ({len(clips)})")
    layout.mark("clip list")
    if not opened:
        return
    flags = imgui.TableFlags_.row_bg | imgui.TableFlags_.borders_inner_v | imgui.TableFlags_.sizing_stretch_prop
    if imgui.begin_table("clips", 5, flags):
        for name in ("clip", "length", "frames", "fps", "keys"):
            imgui.table_setup_column(name)
        imgui.table_headers_row()
        for i, clip in enumerate(clips):
            imgui.table_next_row()
            imgui.table_next_column()
            if imgui.selectable(f"{clip.name}##clip{i}", i == playing, imgui.SelectableFlags_.span_all_columns)[0]:
                _play_clip(host, i)
            layout.mark(f"clip row {clip.name}")
            cells = (f"{clip.duration - clip.start:.2f} s", str(timebase.frame_count(clip)),
                     f"{timebase.clip_rate(clip):g}", str(len(timebase.key_times(clip))))
            for text in cells:
                imgui.table_next_column()
                imgui.text(text)
        imgui.end_table()
    imgui.tree_pop()


def _clock_text(current, now: float):
    """The clip's own time and frame (the playback time runs on unbounded in a loop: not shown)."""
    if current is None:
        imgui.text_disabled("rest pose")
        return
    clip, t = current.clip, current.time_at(now)
    frame = timebase.frame_at(clip, t)
    imgui.text(f"{t:6.3f} s   frame {frame:5.1f} / {timebase.frame_count(clip) - 1}")
    layout.show("clip time", round(float(t), 4))
    layout.show("frame", round(float(frame), 2))
    imgui.set_item_tooltip(f"the clip's time and frame at {timebase.clip_rate(clip):g} fps")


def _key_ticks(clip, length: float):
    """Tick marks under the time slider, one per key, thinned to stay apart (ui.timeline.thinned)."""
    from .timeline import thinned

    lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
    draw = imgui.get_window_draw_list()
    span = max(length - clip.start, 1e-6)
    keys, _ = thinned(timebase.key_times(clip), clip.start, length, hi.x - lo.x)
    col = imgui.get_color_u32((0.9, 0.75, 0.3, 0.8))
    for k in keys:
        x = lo.x + (hi.x - lo.x) * (k - clip.start) / span
        draw.add_line((x, hi.y - 4), (x, hi.y), col)


def _mixer(host: Host, mem: PanelMemory):
    st, model = host.state, host.model
    if not _header("Transitions and layers"):
        return
    names = _clip_names(model)
    if not names:
        return
    _, mem.target_clip = _combo("target", mem.target_clip, names)
    _, mem.fade_duration = _slider("duration", mem.fade_duration, 0.0, 2.0, "%.2f s")
    _, mem.warp = _check("phase sync (warp)", mem.warp)
    target = str(min(mem.target_clip, len(names) - 1))
    if _button("Cross-fade now"):
        st.actions = schedule.crossfade(model, st.actions, target, st.time, mem.fade_duration, mem.warp)
    imgui.same_line()
    if _button("Play after clip"):  # the current clip from 0, then the target, on one timeline
        current = host.current()
        first = str(model.clips.index(current.clip)) if current is not None else None
        st.actions = schedule.then(model, first, target, mem.fade_duration) + schedule.layer_actions(st.actions)
        host.seek(0.0)
    _, mem.blend_weight = _slider("blend weight", mem.blend_weight, 0.0, 1.0)
    if _button("Blend in target"):
        st.actions = schedule.blend(st.actions, target, mem.blend_weight)
    _base_actions(host)
    imgui.separator_text("layers")
    _layers(host, mem)


def _base_actions(host: Host):
    """Every base action: its clip, its weight now (with its fades), an editable weight."""
    st, model = host.state, host.model
    base = schedule.base_actions(st.actions)
    if len(base) < 2:
        return
    imgui.separator_text("mix")
    from ..anim.mixer import weight_at

    for i, a in enumerate(st.actions):
        if a.blend != "mix":
            continue
        imgui.push_id(f"base{i}")
        clip = schedule.clip_of(model, a.clip)
        now = weight_at(a.weight, a.fade_in, a.fade_out, st.time)
        _, weight = imgui.slider_float(f"{clip.name if clip else 'rest'} ({now:.2f} now)", a.weight, 0.0, 1.0)
        if weight != a.weight:
            st.actions[i] = dataclasses.replace(a, weight=weight)
        imgui.pop_id()
    if _button("Keep what plays"):  # drop the faded-out actions and the finished ramps
        st.actions = schedule.settle(model, st.actions, st.time, st.mode)


def _layers(host: Host, mem: PanelMemory):
    st, model = host.state, host.model
    names = _clip_names(model)
    _, mem.layer_clip = _combo("layer clip", mem.layer_clip, names)
    _, mem.layer_weight = _slider("layer weight", mem.layer_weight, 0.0, 1.0)
    _, mem.layer_additive = _check("additive", mem.layer_additive)
    bone = host.view.selected_joint
    label = "Add layer" + ("" if mem.layer_additive else
                           f" on {model.skeleton.names[bone]}" if bone is not None else " (select a bone)")
    clip = str(min(mem.layer_clip, len(names) - 1))
    if _button(label) and (mem.layer_additive or bone is not None):
        st.actions.append(schedule.additive_layer(clip, mem.layer_weight) if mem.layer_additive else
                          schedule.override_layer(clip, model.skeleton.names[bone], mem.layer_weight))
    removed = None
    for i, layer in enumerate(st.actions):
        if layer.blend == "mix":
            continue
        imgui.push_id(i)
        kind = "add" if layer.blend == "add" else (layer.mask or "all")
        name = schedule.clip_of(model, layer.clip)
        _, weight = imgui.slider_float(f"{name.name if name else '?'} [{kind}]", layer.weight, 0.0, 1.0)
        if weight != layer.weight:
            st.actions[i] = layer = dataclasses.replace(layer, weight=weight)
        imgui.same_line()
        if imgui.small_button("x"):
            removed = i
        imgui.pop_id()
    if removed is not None:
        del st.actions[removed]


def _joint_combo(host: Host, label: str, current: str | None, allow_none: str | None = None) -> tuple[bool, str | None]:
    mask = bone_mask(host.model)
    names = [n for n, bone in zip(host.model.skeleton.names, mask, strict=True) if bone or n == current]
    items = ([allow_none] if allow_none else []) + names
    idx = 0 if current is None and allow_none else (items.index(current) if current in items else 0)
    changed, idx = _combo(label, idx, items)
    if not changed:
        return False, current
    return True, None if (allow_none and idx == 0) else items[idx]


def _shake(host: Host, requests: Requests, mem: PanelMemory):
    st = host.state
    if not _header("Procedural shake", True):
        return
    sh = st.shake
    _, st.shake_enabled = _check("shake", st.shake_enabled)
    presets = preset_names()
    items = ["custom"] + presets
    idx = items.index(sh.type) if sh.type in items else 0
    changed, idx = _combo("type", idx, items)
    if changed and idx > 0:
        fade = sh.fade
        st.shake = sh = shake_from_preset(items[idx], host.model.skeleton)  # the rig's own bone
        sh.fade = fade
        st.shake_enabled = True
    _, sh.speed = _slider("shake speed", sh.speed, 0.0, 120.0, "%.1f rad/s")
    _, sh.amplitude = _slider("amplitude", sh.amplitude, 0.0, 2.0)
    _, sh.attenuation = _slider("attenuation", sh.attenuation, -1.0, 1.0)
    changed, v = imgui.slider_float3("trans", list(sh.trans), -3.0, 3.0)
    _tip("trans")
    sh.trans = tuple(v)
    changed, v = imgui.slider_float3("rot (rad)", list(sh.rot), -0.5, 0.5)
    _tip("rot (rad)")
    sh.rot = tuple(v)
    _, sh.fade = _slider("fade", sh.fade, 0.0, 1.0)
    changed, bone = _joint_combo(host, "bone", sh.bone, "(whole skeleton)")
    if changed:
        sh.bone = bone
        host.warnings.clear()
    imgui.separator_text("event trigger")
    _triggers(st, mem, presets)
    active = sum(1 for t in st.triggers if t.start <= st.time <= t.start + t.duration)
    imgui.text(f"{active} active, {len(st.triggers)} scheduled")
    imgui.separator_text("presets (JSON)")
    _, mem.preset_path = imgui.input_text("file", mem.preset_path)
    _tip("preset file")
    if _button("Save preset"):
        requests.save_preset = mem.preset_path
    imgui.same_line()
    if _button("Load preset"):
        requests.load_preset = mem.preset_path
    _wrapped_warnings(host.warnings[-3:])


TUNED = "(the shake above)"


def _triggers(st, mem: PanelMemory, presets: list[str]):
    """Fire the shake being tuned or a preset, now; schedule a rough ride; clear what is scheduled."""
    items = [TUNED] + presets
    _, mem.trigger_preset = _combo("trigger shake", mem.trigger_preset, items)
    _, mem.trigger_strength = _slider("strength", mem.trigger_strength, 0.0, 3.0)
    _, mem.trigger_duration = _slider("length", mem.trigger_duration, 0.1, 3.0, "%.2f s")
    choice = items[min(mem.trigger_preset, len(items) - 1)]
    if _button("Trigger"):
        tuned = dataclasses.replace(st.shake, fade=0.0) if choice == TUNED else None
        st.triggers.append(Trigger(st.shake.type if tuned else choice, st.time, mem.trigger_strength,
                                   mem.trigger_duration, shake=tuned))
    imgui.same_line()
    if _button("Rough terrain"):
        from ..playback.events import rough_terrain_triggers

        st.triggers += [Trigger(t.preset, t.start + st.time, t.strength, t.duration)
                        for t in rough_terrain_triggers(seed=len(st.triggers), duration=20.0)]
    imgui.same_line()
    if _button("Clear triggers"):
        st.triggers.clear()


def _wrapped_warnings(lines: list[str]):
    """Warnings wrap at the panel's edge (never cut)."""
    imgui.push_style_color(imgui.Col_.text, (1.0, 0.8, 0.4, 1.0))
    for w in lines:
        imgui.text_wrapped(w)
    imgui.pop_style_color()


def _secondary(host: Host):
    st = host.state
    if not _header("Noise and springs"):
        return
    n = st.noise
    _, n.enabled = _check("noise shake", n.enabled)
    _, n.amplitude = _slider("noise amplitude", n.amplitude, 0.0, 0.3)
    _, n.frequency = _slider("noise frequency", n.frequency, 0.1, 8.0, "%.2f Hz")
    _, n.attenuation = _slider("noise attenuation", n.attenuation, -0.5, 0.5)
    changed, seed = imgui.input_int("noise seed", n.seed)
    _tip("noise seed")
    if changed:
        n.seed = max(0, seed)
    changed, bone = _joint_combo(host, "noise bone", n.bone, "(whole skeleton)")
    if changed:
        n.bone = bone
    sp = st.spring
    imgui.separator_text("spring chain")
    _, sp.enabled = _check("spring", sp.enabled)
    changed, chain = _joint_combo(host, "chain root", sp.chain)
    if changed:
        sp.chain = chain
    if sp.enabled and sp.chain is None:
        for name in host.model.skeleton.names:
            if "ponytail" in name.lower() or "tail" in name.lower() or "hair" in name.lower():
                sp.chain = name
                break
        else:
            sp.chain = host.model.skeleton.names[-1]
    _, sp.stiffness = _slider("stiffness", sp.stiffness, 5.0, 600.0, "%.0f")
    _, sp.damping = _slider("damping", sp.damping, 0.0, 40.0, "%.1f")
    _, sp.gravity = _slider("gravity", sp.gravity, 0.0, 20.0, "%.1f")


def _view_options(host: Host):
    view = host.view
    if not _header("View", True):
        return
    for i, mode in enumerate(("lbs", "dqs")):
        if i:
            imgui.same_line()
        if imgui.radio_button(mode.upper(), view.skinning == mode):
            view.skinning = mode
        _tip(mode)
    imgui.same_line()
    _, view.cpu_skinning = _check("CPU skinning", view.cpu_skinning)
    changed, k = imgui.slider_int("influences", view.max_influences, 1, 8)
    _tip("influences")
    view.max_influences = k
    _, view.skeleton = _check("skeleton", view.skeleton)
    imgui.same_line()
    _, view.joint_names = _check("joint names", view.joint_names)
    _, view.wireframe = _check("wireframe", view.wireframe)
    imgui.same_line()
    _, view.grid = _check("grid", view.grid)
    imgui.same_line()
    _, view.bind_pose = _check("bind pose", view.bind_pose)
    _, view.heat_map = _check("weight heat map (selected bone)", view.heat_map)
    if view.heat_map and view.selected_joint is None:
        imgui.push_style_color(imgui.Col_.text, (1.0, 0.8, 0.4, 1.0))
        imgui.text_wrapped(HEAT_MAP_HINT)
        imgui.pop_style_color()
        layout.show("heat map hint", HEAT_MAP_HINT)
    _, view.compare = _check("compare: baked | shake only | both", view.compare)
    motion_paths.controls(view)
    samples = [0, 2, 4, 8]
    idx = samples.index(view.msaa) if view.msaa in samples else 2
    changed, idx = _combo("anti-aliasing", idx, ["off", "2x MSAA", "4x MSAA", "8x MSAA"])
    if changed:
        view.msaa = samples[idx]
    if view.msaa <= 1:
        changed, still = _check("4x MSAA on a still frame", view.still_msaa > 1)
        if changed:
            view.still_msaa = 4 if still else 0
    look_controls(view)


def _bones(host: Host):
    view, skel = host.view, host.model.skeleton
    if not _header("Bones", True):
        return
    bones = bone_mask(host.model)  # not the nodes that only carry a mesh
    children = [[] for _ in range(skel.joint_count)]
    for j, p in enumerate(skel.parents):
        if p >= 0 and bones[j]:
            children[p].append(j)
    imgui.begin_child("bone tree", (0, 220 * host.ui_scale), imgui.ChildFlags_.borders)

    def node(j):
        flags = imgui.TreeNodeFlags_.open_on_arrow | imgui.TreeNodeFlags_.default_open
        if not children[j]:
            flags |= imgui.TreeNodeFlags_.leaf
        if view.selected_joint == j:
            flags |= imgui.TreeNodeFlags_.selected
        opened = imgui.tree_node_ex(f"{skel.names[j]}##{j}", flags)
        if imgui.is_item_clicked():
            view.selected_joint = j
        if opened:
            for c in children[j]:
                node(c)
            imgui.tree_pop()

    for root in np.flatnonzero((skel.parents < 0) & bones):
        node(int(root))
    imgui.end_child()
    if view.selected_joint is None:
        imgui.text_disabled("select a bone here or click a joint in the view (skeleton on)")
    else:
        from .inspector import draw_inspector

        draw_inspector(host, view.selected_joint)


def _stats(host: Host):
    if not _header("Stats", True):
        return
    s = host.stats
    imgui.text(f"{s.fps:5.1f} fps   frame {s.frame_ms:5.2f} ms")
    imgui.text(f"pose (CPU) {s.pose_ms:5.2f} ms   draw {s.draw_ms:5.2f} ms   ui {s.ui_ms:5.2f} ms")
    imgui.text_wrapped(f"pose evaluated by: {host.route}")
    m = host.model
    verts = sum(x.vertex_count for x in m.meshes)
    imgui.text(f"{m.skeleton.joint_count} joints, {len(m.skins)} skins, {verts} vertices, "
               f"max {m.source.get('max_influences', 0)} influences")
