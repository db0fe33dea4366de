"""Live plots (implot): the shake factor over the last seconds, and the selected bone's
local rotation and translation over the clip with a draggable playhead."""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui, implot

from . import sections

HISTORY_SECONDS = 4.0


class CurveCache:
    """The selected bone's local curves over the clip, sampled once per (clip, bone, interp)."""

    def __init__(self):
        self.key = None
        self.t = self.rot = self.trans = None

    def get(self, skeleton, clip, joint: int, interp: str):
        key = (id(clip), clip.name, joint, interp)
        if key != self.key:
            from ..anim.sampling import sample

            t = np.linspace(clip.start, clip.duration, 240)
            pose = sample(clip, skeleton, t, interp)
            q = pose.rotation[:, joint]
            q = q * np.where(q[:, 3:4] < 0, -1.0, 1.0)
            # rotation as a rotation vector (axis * angle, radians): continuous and readable
            angle = 2 * np.arctan2(np.linalg.norm(q[:, :3], axis=1), q[:, 3])
            axis = q[:, :3] / np.maximum(np.linalg.norm(q[:, :3], axis=1, keepdims=True), 1e-12)
            self.t, self.rot, self.trans = t, axis * angle[:, None], pose.translation[:, joint]
            self.key = key
        return self.t, self.rot, self.trans


def fit_range(values: np.ndarray, floor: float = 0.05) -> tuple[float, float]:
    """A y range that holds every visible value with 10% to spare (at least +-floor, about 0)."""
    if len(values) == 0:
        return -floor, floor
    lo, hi = float(np.min(values)), float(np.max(values))
    pad = max((hi - lo) * 0.1, 1e-6)
    return min(lo - pad, -floor), max(hi + pad, floor)


def draw_plots(host):
    if not sections.header("Plots"):
        return
    hist = host.shake_history
    if len(hist):
        h = np.asarray(hist)
        if implot.begin_plot("shake factor", (-1, 140 * host.ui_scale)):
            implot.setup_axes("s", "f")
            t1 = float(h[-1, 0])
            implot.setup_axis_limits(implot.ImAxis_.x1, t1 - HISTORY_SECONDS, t1, imgui.Cond_.always)
            visible = h[h[:, 0] >= t1 - HISTORY_SECONDS, 1]
            implot.setup_axis_limits(implot.ImAxis_.y1, *fit_range(visible), imgui.Cond_.always)
            implot.plot_line("f", np.ascontiguousarray(h[:, 0]), np.ascontiguousarray(h[:, 1]))
            implot.end_plot()
    current = host.current()
    joint = host.view.selected_joint
    if current is None or joint is None:
        imgui.text_disabled("select a bone to plot its curves")
        return
    st = host.state
    t, rot, trans = host.curves.get(host.model.skeleton, current.clip, joint, st.interp)
    now = current.time_at(st.time)
    for title, ys, labels in (("local rotation (rad)", rot, "xyz"), ("local translation", trans, "xyz")):
        if implot.begin_plot(f"{title}##{joint}", (-1, 150 * host.ui_scale)):
            implot.setup_axes("clip time (s)", "")
            for k in range(3):
                implot.plot_line(labels[k], t, np.ascontiguousarray(ys[:, k]))
            changed, x, *_ = implot.drag_line_x(0, float(now), (1.0, 0.8, 0.2, 1.0), 2.0)
            if changed:  # drag the playhead to scrub
                st.playing = False
                host.seek(st.time + (x - now) / (current.speed or 1.0))
            implot.end_plot()
