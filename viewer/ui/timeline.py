"""The timeline: the window's full width along the bottom, in the playing clip's frames.

A ruler with frame numbers at the clip's rate, the playhead (click or drag to
scrub), the loop in / out range (shaded; I / O set it at the playhead, Home / End
jump to it), the clip's keys and, on their own row, the selected bone's keys. The
mouse wheel zooms about the pointer, and a zoomed span turns a page when the playhead leaves
it; keys closer than 3 px are thinned to
one key in n with a note ("1 key in 3 shown"), so they never merge into a bar; the feet's contact
rows at the bottom, their labels in a column left of the time axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from imgui_bundle import imgui

from . import blend_pad, layout, motion_paths, timebase
from .controls import NO_NAV

MIN_TICK_PX = 3.0
HEIGHT = 118  # at scale 1, before the user drags its top edge


@dataclass
class TimelineView:
    """The visible clip-time window (zoom), per clip; None: the whole clip."""

    clip_id: int = 0
    lo: float | None = None
    hi: float | None = None

    def span(self, clip) -> tuple[float, float]:
        if self.clip_id != id(clip) or self.lo is None or self.hi is None:
            return clip.start, max(clip.duration, clip.start + 1e-3)
        return self.lo, self.hi

    def zoom(self, clip, about: float, factor: float):
        lo, hi = self.span(clip)
        full = max(clip.duration - clip.start, 1e-3)
        width = float(np.clip((hi - lo) * factor, 2.0 / timebase.clip_rate(clip), full))
        lo = float(np.clip(about - (about - lo) * width / (hi - lo), clip.start, clip.duration - width))
        self.clip_id, self.lo, self.hi = id(clip), lo, lo + width


    def follow(self, clip, now: float) -> tuple[float, float]:
        """The span, zoomed in, turned a page when the playhead has left it (playing on, stepping,
        looping round): it enters again a tenth of the span from the left edge."""
        lo, hi = self.span(clip)
        if self.clip_id == id(clip) and self.lo is not None and not lo <= now <= hi:
            width = hi - lo
            lo = float(np.clip(now - 0.1 * width, clip.start, max(clip.duration - width, clip.start)))
            self.lo, self.hi = lo, lo + width
        return self.span(clip)


def nice_frame_step(frames_visible: float, width_px: float, min_px: float = 60.0) -> int:
    """Label every n frames, n in 1, 2, 5, 10, 20, 50, ..., at least min_px apart."""
    need = frames_visible * min_px / max(width_px, 1.0)
    n = 1
    while n < need:  # 1 -> 2 -> 5 -> 10 -> 20 -> 50 -> ...
        n = n * 5 // 2 if str(n)[0] == "2" else n * 2
    return n


def thinned(keys: np.ndarray, lo: float, hi: float, width_px: float) -> tuple[np.ndarray, int]:
    """The keys in [lo, hi] and every how many are drawn so that ticks stay MIN_TICK_PX apart."""
    inside = keys[(keys >= lo - 1e-9) & (keys <= hi + 1e-9)]
    if len(inside) < 2:
        return inside, 1
    spacing = width_px * float(np.min(np.diff(inside))) / max(hi - lo, 1e-9)
    every = max(1, int(np.ceil(MIN_TICK_PX / max(spacing, 1e-9))))
    return inside[::every], every


def draw_timeline(host, tl: TimelineView, rect: tuple[float, float, float, float], scale: float) -> float:
    """The timeline window over rect (x, y, w, h) in window pixels; returns its height (the user
    may drag its top edge)."""
    x, y, w, h = rect
    imgui.set_next_window_pos((x, y + h), imgui.Cond_.always, (0.0, 1.0))
    imgui.set_next_window_size_constraints((w, 70 * scale), (w, max(h * 0.6, 80 * scale)))
    imgui.set_next_window_size((w, HEIGHT * scale), imgui.Cond_.first_use_ever)
    flags = imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_collapse | imgui.WindowFlags_.no_title_bar \
        | imgui.WindowFlags_.no_scrollbar | NO_NAV
    imgui.begin("Timeline", None, flags)
    height = imgui.get_window_height()
    current = host.current()
    if current is None:
        imgui.text_disabled("no clip plays (rest pose)")
    else:
        _controls(host, current)
        _track(host, current, tl, scale)
    imgui.end()
    return height


def _controls(host, current):
    st, view, clip = host.state, host.view, current.clip
    rate, t = timebase.clip_rate(clip), current.time_at(host.state.time)
    if imgui.button("Pause" if st.playing else "Play"):
        st.playing = not st.playing
    layout.mark("timeline play")
    imgui.same_line()
    imgui.text(f"{clip.name}: frame {timebase.frame_at(clip, t):6.1f} / {timebase.frame_count(clip) - 1}"
               f"   {t:6.3f} s   {rate:g} fps")
    imgui.same_line()
    on = view.loop_range is not None and view.loop_clip == clip.name
    changed, on = imgui.checkbox("loop range", on)
    layout.mark("timeline loop range")
    imgui.set_item_tooltip("play only between the in and out frames (I / O set them at the playhead)")
    if changed:
        view.loop_range, view.loop_clip = ((clip.start, clip.duration), clip.name) if on else (None, None)
    if on:
        lo, hi = view.loop_range
        imgui.same_line()
        imgui.set_next_item_width(150)
        changed, (f0, f1) = imgui.drag_int2("in / out", [int(round(timebase.frame_at(clip, v))) for v in (lo, hi)],
                                            0.2, 0, timebase.frame_count(clip) - 1)
        layout.mark("timeline in out")
        if changed and f1 > f0:
            view.loop_range = (clip.start + f0 / rate, clip.start + f1 / rate)
    layout.show("timeline frame", round(float(timebase.frame_at(clip, t)), 2))


def _track(host, current, tl: TimelineView, scale: float):
    clip, st = current.clip, host.state
    lo, hi = tl.follow(clip, current.time_at(st.time))  # zoomed in: the playhead stays in view
    p0 = imgui.get_cursor_screen_pos()
    width = max(imgui.get_content_region_avail().x, 10.0)
    height = max(imgui.get_content_region_avail().y, 40 * scale)
    imgui.invisible_button("timeline track", (width, height))
    layout.mark("timeline track")
    draw = imgui.get_window_draw_list()
    draw.add_rect_filled(p0, (p0.x + width, p0.y + height), imgui.get_color_u32((0.1, 0.11, 0.13, 1.0)))
    feet = len(motion_paths.contacts(host.model, clip)) if host.view.contacts else 0
    # the contact rows' labels get a column of their own, left of the time axis (they sat on the bars)
    gutter = imgui.calc_text_size("right foot").x + 10 * scale if feet else 0.0
    x0, span = p0.x + gutter, max(width - gutter, 10.0)
    x_of = lambda t: x0 + (t - lo) / (hi - lo) * span  # noqa: E731
    layout.show("timeline axis", (float(x0), float(x0 + span)))
    _loop_shade(host.view, clip, draw, x_of, p0.y, p0.y + height)
    _ruler(clip, draw, lo, hi, (x0, p0.y), span, scale)
    rows = [("keys", timebase.key_times(clip), (0.85, 0.7, 0.3, 0.8))]
    joint = host.view.selected_joint
    if joint is not None:
        rows.append((host.model.skeleton.names[joint], timebase.joint_key_times(clip, joint), (0.4, 0.85, 1.0, 1.0)))
    bar = imgui.get_text_line_height()  # a contact row's height: its label fits
    contacts_top = p0.y + height - feet * (bar + 2)  # the key rows and their notes stay above it
    keys_top = p0.y + 20 * scale
    row_h = (contacts_top - 2 - keys_top) / max(len(rows), 1)
    for k, (label, keys, colour) in enumerate(rows):
        top = keys_top + k * row_h
        _key_row(draw, keys, lo, hi, x0, span, top, max(min(row_h - 4 * scale, 16 * scale), 2.0), colour, label,
                 contacts_top - 2)
    if feet:  # under the keys: when each foot is planted
        motion_paths.draw_contact_rows(draw, host.model, clip, lo, hi, x0, span, contacts_top, bar, p0.x + 4)
        # a graph's blend led by this clip: where the blended feet come down (its sync markers)
        layout.show("timeline sync markers",
                    blend_pad.draw_marker_ticks(draw, host, clip, lo, hi, x0, span, contacts_top, bar))
    now = current.time_at(st.time)
    if lo <= now <= hi:
        xp = x_of(now)
        draw.add_line((xp, p0.y), (xp, p0.y + height), imgui.get_color_u32((1.0, 0.35, 0.3, 1.0)), 2.0)
    _track_input(host, current, tl, lo, hi, x0, span)


def _ruler(clip, draw, lo, hi, p0, width, scale):
    """Frame numbers along the axis from p0 (x, y), ``width`` pixels long."""
    rate = timebase.clip_rate(clip)
    f_lo, f_hi = timebase.frame_at(clip, lo), timebase.frame_at(clip, hi)
    step = nice_frame_step(f_hi - f_lo, width)
    col, text_col = imgui.get_color_u32((0.5, 0.52, 0.58, 1.0)), imgui.get_color_u32((0.75, 0.77, 0.8, 1.0))
    for f in range(int(np.ceil(f_lo / step)) * step, int(f_hi) + 1, step):
        x = p0[0] + (clip.start + f / rate - lo) / (hi - lo) * width
        draw.add_line((x, p0[1]), (x, p0[1] + 16 * scale), col)
        draw.add_text((x + 3, p0[1] + 1), text_col, str(f))


def key_note(label: str, count: int, every: int) -> str:
    """A key row's note: how many keys, and how many of them a zoomed-out row shows."""
    note = f"{label}: {count} keys" if count else f"{label}: no keys in this clip"
    return note + (f" (1 key in {every} shown: zoom in with the wheel)" if every > 1 else "")


def _key_row(draw, keys, lo, hi, x0, width, top, h, colour, label, bottom):
    """The keys as ticks from ``top``, its note at the right; nothing below ``bottom`` (the contact rows)."""
    shown, every = thinned(keys, lo, hi, width)
    col = imgui.get_color_u32(colour)
    xs = x0 + (shown - lo) / (hi - lo) * width
    y1 = min(top + h, bottom)
    for x in xs:
        draw.add_line((float(x), top), (float(x), y1), col)
    note = key_note(label, len(keys), every)
    size = imgui.calc_text_size(note)
    x = x0 + width - size.x - 6
    rect = None
    if top + size.y <= bottom:  # else no room above the contact rows: the ticks alone
        draw.add_rect_filled((x - 4, top), (x0 + width, top + size.y), imgui.get_color_u32((0.1, 0.11, 0.13, 0.85)))
        draw.add_text((x, top), imgui.get_color_u32((0.8, 0.8, 0.8, 0.9)), note)
        rect = (float(x), float(top), float(x + size.x), float(top + size.y))
    layout.show(f"timeline keys {label}", [len(keys), every])
    layout.show(f"timeline note {label}", rect)


def _loop_shade(view, clip, draw, x_of, y0, y1):
    if view.loop_range is None or view.loop_clip != clip.name:
        return
    a, b = (x_of(v) for v in view.loop_range)
    draw.add_rect_filled((a, y0), (b, y1), imgui.get_color_u32((0.3, 0.5, 0.9, 0.18)))
    for x in (a, b):
        draw.add_line((x, y0), (x, y1), imgui.get_color_u32((0.4, 0.6, 1.0, 0.9)), 2.0)


def _track_input(host, current, tl: TimelineView, lo, hi, x0, width):
    clip, st = current.clip, host.state
    io = imgui.get_io()
    if imgui.is_item_hovered() and io.mouse_wheel:
        about = lo + (io.mouse_pos.x - x0) / width * (hi - lo)
        tl.zoom(clip, about, 0.8 ** io.mouse_wheel)
    if imgui.is_item_active():  # click or drag: scrub, on the clip's frames
        rate = timebase.clip_rate(clip)
        t = lo + float(np.clip((io.mouse_pos.x - x0) / width, 0.0, 1.0)) * (hi - lo)
        t = clip.start + round((t - clip.start) * rate) / rate
        st.playing = False
        now = current.time_at(st.time)
        if abs(t - now) > 1e-9:
            host.seek(st.time + (t - now) / (current.speed or 1.0))


def set_range_edge(host, edge: str):
    """I / O: the loop range's in (or out) at the playhead."""
    current = host.current()
    if current is None:
        return
    view, clip = host.view, current.clip
    t = current.time_at(host.state.time)
    lo, hi = view.loop_range if view.loop_range is not None and view.loop_clip == clip.name \
        else (clip.start, clip.duration)
    lo, hi = (t, max(hi, t + 1e-3)) if edge == "in" else (min(lo, t - 1e-3), t)
    view.loop_range, view.loop_clip = (max(lo, clip.start), min(hi, clip.duration)), clip.name
