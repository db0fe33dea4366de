"""The panel's Playblast section: one button records the 3D view over the playing clip (its loop
range where one is set) at the clip's rate into a PNG folder, a GIF or an MP4, as `viewer
render-anim` does; the app runs it (render.playblast), a frame per window frame, and the section
shows its progress with a Cancel."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

from imgui_bundle import imgui

from . import layout, sections, timebase
from .files import config_dir

_MEMORY: dict = {"path": None, "default": None}  # None: default_path for the open model
GIF_MAX_FPS = 50  # a GIF's delays are whole 1/100 s, and browsers play 1/100 s or less as 1/10 s
LABELS = {"png": "PNG frames (a folder)", "gif": "GIF", "mp4": "MP4 video (ffmpeg)"}


def default_path(model) -> Path:
    """Where a playblast goes unless told: the config folder's playblasts/MODEL.gif (out/playblast.gif
    relative to the working directory wrote into the repository)."""
    return config_dir() / "playblasts" / f"{Path(model.path).stem}.gif"


def kind_of(path: str) -> str:
    """What the path names: .gif, .mp4 (.mov, .mkv) or else a folder of PNGs."""
    suffix = Path(path).suffix.lower()
    return "gif" if suffix == ".gif" else "mp4" if suffix in (".mp4", ".mov", ".mkv") else "png"


def draw_playblast(host, requests) -> None:
    opened = sections.header("Playblast")
    layout.mark("header Playblast")
    if not opened:
        return
    view, current = host.view, host.current()
    if view.playblast_progress is not None:
        done = view.playblast_progress >= 1.0
        imgui.progress_bar(view.playblast_progress, (-1, 0),
                           "writing the file" if done else f"recording {view.playblast_progress:.0%}")
        if imgui.button("Cancel"):
            requests.stop_playblast = True
        layout.mark("playblast cancel")
        imgui.text_wrapped("the camera and the pose are recorded as they were at Record: orbiting or edits "
                           "change the window now and the recording not")
        return
    default = str(default_path(host.model))
    if _MEMORY["path"] in (None, _MEMORY.get("default")):  # untouched: the open model's default
        _MEMORY["path"] = _MEMORY["default"] = default
    _, _MEMORY["path"] = imgui.input_text("playblast to", _MEMORY["path"])
    layout.mark("playblast path")
    if _MEMORY["path"].strip():
        target = Path(_MEMORY["path"]).expanduser().resolve()
        imgui.text_disabled(f"to {target}")
        layout.show("playblast target", str(target))
    kind = kind_of(_MEMORY["path"])
    no_video = kind == "mp4" and shutil.which("ffmpeg") is None
    if current is None:
        imgui.text_disabled("no clip plays: nothing to record")
        return
    times, rate = frame_times(host.state, view, current, kind)
    imgui.text_disabled(f"{LABELS[kind]}, {len(times)} frames at {rate:g} fps"
                        + ("  (needs ffmpeg on PATH)" if no_video else ""))
    layout.show("playblast frames", len(times))
    imgui.begin_disabled(no_video or not _MEMORY["path"].strip())
    if imgui.button("Record playblast"):
        requests.playblast = _MEMORY["path"].strip()
    imgui.end_disabled()
    layout.mark("playblast record")


def gif_every(rate: float) -> int:
    """A GIF records every k-th frame, so that it plays at most GIF_MAX_FPS (60 fps: every 2nd, 30 fps)."""
    return max(1, math.ceil(rate / GIF_MAX_FPS - 1e-6))


def frame_times(st, view, current, kind: str = "png") -> tuple[list[float], float] | None:
    """The playback times of the frames of ``current``'s clip (the action playing, mixer.ClipAction; its
    loop range where one is set) and their rate (a GIF's every k-th frame, gif_every); None when no
    clip plays."""
    if current is None:
        return None
    clip, rate, now = current.clip, timebase.clip_rate(current.clip), current.time_at(st.time)
    lo, hi = view.loop_range if view.loop_range and view.loop_clip == clip.name else (clip.start, clip.duration)
    every = gif_every(rate) if kind == "gif" else 1
    frames = range(0, int(round((hi - lo) * rate)) + 1, every)
    return [st.time + (lo + k / rate - now) / (current.speed or 1.0) for k in frames], rate / every
