"""Motion paths and contact bars: the selected bone's trajectory over the playing clip drawn in the
view, with onion-skin ghosts of the skeleton every few frames, and each foot's detected contacts
(anim.ik.foot_contacts, what foot locking pins) as bars on the timeline.

The clip's poses are sampled once per (model, clip) at its own rate (anim.retarget.bake_times, at
most MAX_SAMPLES) on the keyed clip alone: the layers after the mixer (root motion, IK) and the
procedural ones are not in them.
"""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui

from ..anim.ik import foot_contacts
from ..anim.pose import evaluate
from ..anim.retarget import bake_times
from ..playback.bone_map import analyse
from ..playback.motion import skin_keep
from . import layout
from .bones import bone_mask
from .overlay import project
from .timebase import clip_rate, frame_count

MAX_SAMPLES = 600
MAX_GHOSTS = 30  # onion-skin ghosts drawn at most, chosen evenly over the clip
MAX_JOINT_POSES = 200_000  # samples x joints: 25 MB of world matrices at most, whatever the rig
SIDES = ("left", "right")
# (id(model), id(clip), what) -> (model, clip, value): the objects keep the ids theirs. Two models at
# most: the window opening file after file kept up to 32 old models alive (1000 opens: 1.33x RSS).
_cache: dict = {}


def _cached(model, clip, what: str, make):
    key = (id(model), id(clip), what)
    hit = _cache.get(key)
    if hit is None or hit[0] is not model or hit[1] is not clip:
        models = {id(m) for m, _, _ in _cache.values()}
        if len(_cache) > 32 or (id(model) not in models and len(models) >= 2):
            _cache.clear()  # a third model: the poses of those no longer shown, and the models, go
        hit = _cache[key] = (model, clip, make())
    return hit[2]


def clip_worlds(model, clip) -> tuple[np.ndarray, np.ndarray]:
    """(times (F,) in clip seconds, every joint's world matrix (F, J, 4, 4)) over the clip."""
    def make():
        times = bake_times(clip)
        most = max(2, min(MAX_SAMPLES, MAX_JOINT_POSES // max(model.skeleton.joint_count, 1)))
        if len(times) > most:
            times = np.linspace(clip.start, clip.duration, most)
        return times, evaluate(model.skeleton, [], clip, times).world
    return _cached(model, clip, "worlds", make)


def contacts(model, clip) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(side, times, in contact (F,) bool) for each foot the humanoid map finds; [] for other rigs."""
    def make():
        human = analyse(model.skeleton, skin_keep(model))
        times, world = clip_worlds(model, clip)
        return [(side, times, foot_contacts(world[:, human.joints[f"{side}_foot"], :3, 3], times, human.leg_length))
                for side in SIDES if f"{side}_foot" in human.joints]
    return _cached(model, clip, "contacts", make)


def controls(view) -> None:
    """The View section's switches."""
    _, view.motion_path = imgui.checkbox("motion path (selected bone)", view.motion_path)
    imgui.set_item_tooltip("the selected bone's path over the playing clip, drawn in the view")
    layout.mark("motion path")
    imgui.set_next_item_width(120)
    _, view.ghost_step = imgui.slider_int("ghosts every", view.ghost_step, 0, 30, "%d frames")
    imgui.set_item_tooltip(f"onion skin: the skeleton every N frames (0: none), {MAX_GHOSTS} ghosts at most")
    _, view.contacts = imgui.checkbox("foot contacts on the timeline", view.contacts)
    imgui.set_item_tooltip("the frames each foot is planted (low and slow): what foot locking pins")


def draw_in_view(model, clip, now: float, view, view_proj, viewport) -> None:
    """The path of view.selected_joint over ``clip`` with a dot where it is at clip time ``now``, and
    the ghosts, as the View section asks."""
    if clip is None or not (view.ghost_step > 0 or (view.motion_path and view.selected_joint is not None)):
        return
    times, world = clip_worlds(model, clip)
    draw = imgui.get_background_draw_list()
    if view.ghost_step > 0:
        _ghosts(draw, model, clip, view.ghost_step, view_proj, viewport)
    if not (view.motion_path and view.selected_joint is not None):
        return
    path = world[:, view.selected_joint, :3, 3]
    pts = project(view_proj, path, viewport)
    col = imgui.get_color_u32((1.0, 0.85, 0.3, 0.9))
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        if np.isfinite(a).all() and np.isfinite(b).all():
            draw.add_line((float(a[0]), float(a[1])), (float(b[0]), float(b[1])), col, 2.0)
    here = project(view_proj, np.array([[np.interp(now, times, path[:, k]) for k in range(3)]]), viewport)[0]
    if np.isfinite(here).all():
        draw.add_circle_filled((float(here[0]), float(here[1])), 4.0, col)
    layout.show("motion path", int(len(pts)))


def ghost_times(clip, step: int) -> np.ndarray:
    """Clip times of the ghosts: every ``step`` real frames at the clip's rate, at most MAX_GHOSTS of
    them chosen evenly over the clip (a 2752-frame clip at step 1 draws 30, not 2752)."""
    frames = np.arange(0, frame_count(clip), max(int(step), 1))
    if len(frames) > MAX_GHOSTS:
        frames = frames[np.unique(np.round(np.linspace(0, len(frames) - 1, MAX_GHOSTS)).astype(int))]
    return clip.start + frames / clip_rate(clip)


def ghost_chains(model) -> list[np.ndarray]:
    """The ghost's bones as joint chains (each a polyline, parent first). A bone is drawn only when
    it and its parent are skin joints (or bones of a skin-less rig): Xbot's Armature node at the
    origin drew a line from every ghost's hips to it."""
    skel = model.skeleton
    ok = bone_mask(model).copy()
    if model.skins:
        skin = np.zeros(skel.joint_count, bool)
        for s in model.skins:
            skin[np.asarray(s.joints, int)] = True
        ok &= skin
    chains: list[list[int]] = []
    open_end: dict[int, int] = {}  # a chain's last joint -> the chain, while no child continued it
    for j in range(skel.joint_count):
        p = int(skel.parents[j])
        if not ok[j] or p < 0 or not ok[p]:
            continue
        k = open_end.pop(p, None)
        if k is None:
            k = len(chains)
            chains.append([p])
        chains[k].append(j)
        open_end[j] = k
    return [np.asarray(c, int) for c in chains]


def _ghosts(draw, model, clip, step: int, view_proj, viewport) -> None:
    def make():
        times = ghost_times(clip, step)
        return times, evaluate(model.skeleton, [], clip, times).world[:, :, :3, 3]
    times, points = _cached(model, clip, f"ghosts {step}", make)
    chains = _cached(model, None, "ghost chains", lambda: ghost_chains(model))
    if not chains:
        return
    joints = np.concatenate(chains)
    pts = project(view_proj, points[:, joints].reshape(-1, 3), viewport).reshape(len(times), len(joints), 2)
    ok = np.isfinite(pts).all(axis=2)
    bounds = np.cumsum([0] + [len(c) for c in chains])
    col = imgui.get_color_u32((0.6, 0.8, 1.0, 0.35))
    calls = 0
    for g in range(len(times)):
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            if ok[g, a:b].all():
                line = [tuple(p) for p in pts[g, a:b].tolist()]
                draw.add_polyline(line, col, thickness=1.0, flags=0)
                calls += 1
    layout.show("ghosts", len(times))
    layout.show("ghost draw calls", calls)


def draw_contact_rows(draw, model, clip, lo: float, hi: float, x0: float, width: float, top: float,
                      h: float, label_x: float) -> None:
    """Each foot's contacts as bars over the timeline's [lo, hi] (x0 .. x0 + width), one row per foot
    from ``top``, labelled at ``label_x`` (the timeline's column left of x0: not on the bars)."""
    rows = contacts(model, clip)
    cols = {"left": (0.45, 0.9, 0.5, 0.85), "right": (0.95, 0.55, 0.85, 0.85)}
    for k, (side, times, mask) in enumerate(rows):
        y = top + k * (h + 2)
        starts = np.flatnonzero(mask & ~np.r_[False, mask[:-1]])
        ends = np.flatnonzero(mask & ~np.r_[mask[1:], False])
        for s, e in zip(starts, ends, strict=True):
            a, b = max(times[s], lo), min(times[e], hi)
            if b >= a:
                xa, xb = x0 + (a - lo) / (hi - lo) * width, x0 + (b - lo) / (hi - lo) * width
                draw.add_rect_filled((xa, y), (max(xb, xa + 2), y + h), imgui.get_color_u32(cols[side]))
        draw.add_text((label_x, y), imgui.get_color_u32((0.95, 0.95, 0.95, 0.95)), f"{side} foot")
        size = imgui.calc_text_size(f"{side} foot")
        layout.show(f"timeline contacts {side}", int(len(starts)))
        layout.show(f"timeline contact label {side}", (float(label_x), float(y), float(label_x + size.x),
                                                       float(y + size.y), float(x0)))
