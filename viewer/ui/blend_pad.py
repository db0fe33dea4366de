"""The panel's graph section: the graph's parameters as sliders, each blend space playing as a pad
(a slider for 1-D, a 2-D pad to drag) with its points, triangles, the current weights and the
leader drawn on it, and each state machine's states with the active one and the fade in progress.

It reads the graph through ``Host.graph`` (playback/graph_run.GraphPlayback: what plays now, the
live run under the window's clock) and edits only ``AnimState.params`` (plain data): a moved
slider or a dragged pad holds that parameter at the value, over the graph's default or keys.
The geometry (``Pad``) and the walk over the run (``blend_players``, ``machines``) are plain
Python, tested without a window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..playback.graph import is_constant
from ..playback.state_machine import BlendPlayer, MachinePlayer

PAD_SIZE = 220.0  # the 2-D pad's side at ui scale 1, pixels
TRACK_HEIGHT = 34.0  # the 1-D track's height
SAMPLE_RADIUS = 4.0
INPUT_RADIUS = 5.0


def blend_players(player, name: str = "root") -> list[tuple[str, BlendPlayer]]:
    """Every blend space audible in the run (the current states' and those fading out), by path."""
    if isinstance(player, BlendPlayer):
        return [(name, player)]
    out = []
    if isinstance(player, MachinePlayer):
        out += blend_players(player.player, f"{name}/{player.current}")
        for k, (p, _) in enumerate(player.outgoing):
            out += blend_players(p, f"{name}/fading {k + 1}")
    return out


def machines(player, name: str = "root") -> list[tuple[str, MachinePlayer]]:
    """Every state machine in the run, outermost first."""
    if not isinstance(player, MachinePlayer):
        return []
    return [(name, player)] + machines(player.player, f"{name}/{player.current}")


def axis_of(playback, parameter: str):
    """The first blend-space axis driven by ``parameter`` (its slider's range), or None."""
    for spec in _blend_specs(playback.graph.root):
        for p, axis in zip(spec.parameters, spec.axes, strict=True):
            if p == parameter:
                return axis
    return None


def _blend_specs(spec) -> list:
    from ..playback.graph import BlendSpec, MachineSpec

    if isinstance(spec, BlendSpec):
        return [spec]
    if isinstance(spec, MachineSpec):
        return [b for s in spec.states.values() for b in _blend_specs(s)]
    return []


@dataclass(frozen=True)
class Pad:
    """A blend space's rectangle on screen: parameter space (x right, y up) <-> pixels."""

    x0: float
    y0: float
    width: float
    height: float
    axes: tuple  # Axis per dimension (1 or 2)

    def to_screen(self, *point) -> tuple[float, float]:
        ax = self.axes[0]
        px = self.x0 + (float(point[0]) - ax.min) / ax.span * self.width
        if len(self.axes) == 1:
            return px, self.y0 + 0.5 * self.height
        ay = self.axes[1]
        return px, self.y0 + self.height - (float(point[1]) - ay.min) / ay.span * self.height

    def to_params(self, px: float, py: float) -> tuple[float, ...]:
        """The parameter values under a pixel, held within each axis's range."""
        ax = self.axes[0]
        x = ax.min + np.clip((px - self.x0) / self.width, 0.0, 1.0) * ax.span
        if len(self.axes) == 1:
            return (float(x),)
        ay = self.axes[1]
        y = ay.min + np.clip((self.y0 + self.height - py) / self.height, 0.0, 1.0) * ay.span
        return float(x), float(y)


def draw_graph(host) -> None:
    """The section; nothing without a graph."""
    playback = host.graph() if getattr(host, "graph", None) is not None else None
    if host.state.graph is None or playback is None:
        return
    from imgui_bundle import imgui

    from . import layout, sections

    opened = sections.header("Blend spaces and states", default_open=True)
    layout.mark("graph")
    if not opened:
        return
    run = playback.player(host.state.time)
    params = playback.run().params_at(host.state.time)
    params.update({k: v for k, v in host.state.params.items() if is_constant(v)})
    _parameters(host, playback, params)
    for name, bp in blend_players(run):
        imgui.push_id(f"pad {name}")
        imgui.separator_text(f"{name}: {bp.spec.sync} sync")
        _pad(host, bp, params)
        imgui.pop_id()
    for name, m in machines(run):
        imgui.push_id(f"machine {name}")
        _machine(m, name)
        imgui.pop_id()


def _parameters(host, playback, params: dict) -> None:
    """A slider per parameter (over its axis's range), a checkbox for a true / false one; a keyed one
    shows its value now, and its slider holds it from there."""
    from imgui_bundle import imgui

    for name, value in sorted(playback.values().items()):
        now = float(params.get(name, 0.0))
        axis = axis_of(playback, name)
        if isinstance(value, bool):
            changed, on = imgui.checkbox(f"{name}##param", bool(now))
            if changed:
                host.state.params[name] = bool(on)
            continue
        lo, hi = (axis.min, axis.max) if axis is not None else (min(0.0, now), max(1.0, now))
        label = f"{name}##param" if is_constant(value) else f"{name} (keyed)##param"
        changed, x = imgui.slider_float(label, now, float(lo), float(hi), "%.3f")
        if changed:
            host.state.params[name] = float(x)


def _pad(host, bp: BlendPlayer, params: dict) -> None:
    from imgui_bundle import imgui

    scale = getattr(host, "ui_scale", 1.0) or 1.0
    dims = len(bp.spec.axes)
    width = min(PAD_SIZE * scale, max(imgui.get_content_region_avail().x, 60.0))
    height = width if dims == 2 else TRACK_HEIGHT * scale
    if dims == 2:  # room above for the labels of the samples on the top edge (they overprinted the heading)
        imgui.dummy(imgui.ImVec2(1.0, 14.0 * scale))
    origin = imgui.get_cursor_screen_pos()
    pad = Pad(origin.x, origin.y, width, height, bp.spec.axes)
    imgui.invisible_button("##pad", (width, height))
    if imgui.is_item_active():
        mouse = imgui.get_mouse_pos()
        for p, v in zip(bp.spec.parameters, pad.to_params(mouse.x, mouse.y), strict=True):
            host.state.params[p] = v
            params[p] = v
    _draw_pad(imgui, pad, bp, params)
    weights = bp.weights(params)
    leader = bp.leader(params)
    for k, s in enumerate(bp.spec.samples):
        if weights[k] > 0:
            mark = " (leader)" if k == leader and bp.spec.sync != "none" else ""
            imgui.text(f"{s.clip}: {weights[k]:.2f}{mark}")


def _draw_pad(imgui, pad: Pad, bp: BlendPlayer, params: dict) -> None:
    draw = imgui.get_window_draw_list()
    frame = imgui.get_color_u32((0.16, 0.17, 0.2, 1.0))
    edge = imgui.get_color_u32((0.45, 0.5, 0.6, 0.9))
    draw.add_rect_filled((pad.x0, pad.y0), (pad.x0 + pad.width, pad.y0 + pad.height), frame, 3.0)
    points = [s.at for s in bp.spec.samples]
    if len(pad.axes) == 1:
        a, b = pad.to_screen(pad.axes[0].min), pad.to_screen(pad.axes[0].max)
        draw.add_line(a, b, edge, 1.5)
    for tri in getattr(bp.space, "triangles", ()):
        corners = [pad.to_screen(*points[int(i)]) for i in tri]
        for i in range(3):
            draw.add_line(corners[i], corners[(i + 1) % 3], edge, 1.0)
    weights = bp.weights(params)
    leader = bp.leader(params)
    for k, at in enumerate(points):
        x, y = pad.to_screen(*at)
        w = float(weights[k])
        draw.add_circle_filled((x, y), SAMPLE_RADIUS + 8.0 * w, imgui.get_color_u32((0.3, 0.75, 1.0, 0.35 + 0.6 * w)))
        if k == leader and bp.spec.sync != "none":
            draw.add_circle((x, y), SAMPLE_RADIUS + 11.0, imgui.get_color_u32((1.0, 0.85, 0.3, 1.0)), 0, 2.0)
        # beside the leader's ring, not under it
        draw.add_text((x + SAMPLE_RADIUS + 12.0, y - 16.0), imgui.get_color_u32((0.92, 0.92, 0.92, 1.0)),
                      bp.spec.samples[k].clip)
    here = pad.to_screen(*bp.inputs(params))
    draw.add_circle_filled(here, INPUT_RADIUS, imgui.get_color_u32((1.0, 0.4, 0.3, 1.0)))


def _machine(m: MachinePlayer, name: str) -> None:
    from imgui_bundle import imgui

    imgui.separator_text(f"{name}: state machine")
    for state in m.spec.states:
        active = state == m.current
        fading = m.transition is not None and state == m.previous and not active
        colour = (0.4, 1.0, 0.5, 1.0) if active else ((1.0, 0.8, 0.4, 1.0) if fading else (0.7, 0.7, 0.7, 1.0))
        imgui.text_colored(colour, f"{'>' if active else ' '} {state}")
    if m.transition is not None:
        tr = m.transition
        imgui.progress_bar(m.progress(), (-1.0, 0.0), f"{tr.src} -> {tr.dst} ({tr.switch}, {tr.duration:g} s)")


def leader_markers(host, clip) -> list[tuple[float, str]]:
    """The sync markers (clip time, label) of ``clip`` where it leads a markers-synced blend space
    now: where the blended feet come down, every follower aligned to them. [] otherwise."""
    playback = host.graph() if getattr(host, "graph", None) is not None else None
    if host.state.graph is None or playback is None or clip is None:
        return []
    params = playback.run().params_at(host.state.time)
    for _, bp in blend_players(playback.player(host.state.time)):
        if bp.spec.sync != "markers":
            continue
        k = bp.leader(params)
        if bp.clips[k] is clip and k not in bp.group.free:
            return sorted(bp.group.tracks[k].markers)
    return []


def draw_marker_ticks(draw, host, clip, lo: float, hi: float, x0: float, width: float, top: float,
                      h: float) -> int:
    """The leader's markers as ticks across the timeline's contact rows (left foot's row, then the
    right's, as motion_paths draws them); how many were drawn."""
    from imgui_bundle import imgui

    rows = {"left": 0, "right": 1}
    colour = imgui.get_color_u32((1.0, 0.85, 0.3, 1.0))
    drawn = 0
    for t, label in leader_markers(host, clip):
        if not lo <= t <= hi or hi <= lo:
            continue
        x = x0 + (t - lo) / (hi - lo) * width
        y = top + rows.get(label, 0) * (h + 2)
        draw.add_line((x, y - 2), (x, y + h + 2), colour, 2.0)
        drawn += 1
    return drawn
