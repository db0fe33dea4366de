"""The panel's morph targets: each mesh's targets with a slider (a hand-set weight, over the clips)
and its weights plotted over the playing clip with a draggable playhead.

Hand-set weights live in ``AnimState.morph_overrides`` (flat slot -> weight), which the Engine
applies after the mixer, so they hold whatever plays; a slider's box un-sets it again.
"""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui, implot

from . import layout, sections

SAMPLES = 240


class MorphCurves:
    """One mesh's weights over a clip, sampled once per (clip, mesh, interp)."""

    def __init__(self):
        self.key = None
        self.t = self.w = None

    def get(self, skeleton, clip, node: int, interp: str):
        key = (id(clip), clip.name, node, interp)
        if key != self.key:
            from ..anim.sampling import sample

            self.t = np.linspace(clip.start, clip.duration, SAMPLES)
            self.w = sample(clip, skeleton, self.t, interp).weights[:, skeleton.morph.slots(node)]
            self.key = key
        return self.t, self.w


_CURVES: dict[int, MorphCurves] = {}  # per mesh node, across frames (the Host is rebuilt every frame)


def morphed_meshes(model) -> list:
    return [m for m in model.meshes if m.in_scene and m.target_count]


def draw_morphs(host) -> None:
    meshes = morphed_meshes(host.model)
    if not meshes:
        return
    opened = sections.header("Morph targets")
    layout.mark("morph targets")
    if not opened:
        return
    current = host.current()
    for mesh in meshes:
        imgui.push_id(f"morph{mesh.node}")
        imgui.separator_text(f"{mesh.name} ({mesh.target_count} targets)")
        weights_now = _weights_now(host, current, mesh)
        _sliders(host, mesh, weights_now)
        if current is not None and any(t.path == "weights" for t in current.clip.morph_tracks):
            _plot(host, current, mesh)
        imgui.pop_id()


def _weights_now(host, current, mesh) -> np.ndarray:
    """What the clips give this mesh now (the plot's samples at the playhead; the defaults at rest)."""
    skel = host.model.skeleton
    if current is None:
        return skel.morph.rest[skel.morph.slots(mesh.node)]
    from ..anim.sampling import sample

    t = current.time_at(host.state.time)
    return sample(current.clip, skel, [t], host.state.interp).weights[0, skel.morph.slots(mesh.node)]


def _sliders(host, mesh, weights_now: np.ndarray) -> None:
    overrides = host.state.morph_overrides
    first = host.model.skeleton.morph.slots(mesh.node).start
    for i, name in enumerate(mesh.target_names):
        slot = first + i
        held = slot in overrides
        changed, on = imgui.checkbox(f"##hold{i}", held)
        layout.mark(f"morph hold {mesh.name}/{name}")
        if changed:
            if on:
                overrides[slot] = float(weights_now[i])
            else:
                overrides.pop(slot, None)
        imgui.same_line()
        value = overrides.get(slot, float(weights_now[i]))
        moved, value = imgui.slider_float(f"{name}##w{i}", value, 0.0, 1.0, "%.3f")
        layout.mark(f"morph {mesh.name}/{name}")
        if moved:  # moving a slider holds it
            overrides[slot] = float(value)
    if any(first + i in overrides for i in range(mesh.target_count)) and imgui.button("release all"):
        for i in range(mesh.target_count):
            overrides.pop(first + i, None)


def _plot(host, current, mesh) -> None:
    curves = _CURVES.setdefault(mesh.node, MorphCurves())
    st = host.state
    t, w = curves.get(host.model.skeleton, current.clip, mesh.node, st.interp)
    now = current.time_at(st.time)
    if implot.begin_plot(f"weights over '{current.clip.name}'##{mesh.node}", (-1, 150 * host.ui_scale)):
        implot.setup_axes("clip time (s)", "weight")
        for i, name in enumerate(mesh.target_names):
            implot.plot_line(name, t, np.ascontiguousarray(w[:, i]))
        changed, x, *_ = implot.drag_line_x(0, float(now), (1.0, 0.8, 0.2, 1.0), 2.0)
        if changed:  # drag the playhead to scrub
            st.playing = False
            host.seek(st.time + (x - now) / (current.speed or 1.0))
        implot.end_plot()
