"""Thumbnails for the report, drawn headless in the worker: a still PNG per asset and, on request,
an animated GIF strip per clip. One view per asset, released before the next asset."""

from __future__ import annotations

import io

import numpy as np

STILL = (192, 192)
STRIP = (128, 128)
STRIP_FRAMES = 12
MAX_CLIPS = 16  # a library's character may carry hundreds of clips; the first ones show what it is


def render_thumbnails(character, mode: str) -> dict:
    """{"still": PNG bytes, "clips": {clip name: GIF bytes}} for ``mode`` still | clips."""
    from ..api import camera_for
    from ..render.headless import HeadlessView
    from ..render.renderer import RenderOptions

    model = character.model
    out = {"clips": {}}
    clips = model.clips
    first = clips[0] if clips else None
    options = RenderOptions(look="fast", shadow=False)
    with HeadlessView(model, STILL, samples=4, max_texture_size=256) as view:
        pose = character.pose(0 if first else "none", _middle(first))
        camera, ground = _framed(pose)  # the pose itself, not the ground a walk covers (a BVH take: 3 m)
        out["still"] = _png(view.render(pose.raw, camera, options, ground=ground))
    if mode != "clips" or not clips:
        return out
    with HeadlessView(model, STRIP, samples=0, max_texture_size=128) as view:
        for index, clip in enumerate(clips[:MAX_CLIPS]):
            camera, ground = camera_for(model, clip, STRIP)
            span = max(clip.duration - clip.start, 0.0)
            frames = [view.render(character.pose(index, clip.start + span * k / STRIP_FRAMES).raw, camera, options,
                                  ground=ground) for k in range(STRIP_FRAMES if span > 0 else 1)]
            out["clips"][clip.name] = _gif(frames, span / max(len(frames), 1))
    return out


def _framed(pose):
    """An orbit camera on this pose's drawn points (its joints when nothing is drawn), and its bounds."""
    from ..render.camera import OrbitCamera

    points = pose.positions if len(pose.positions) else pose.world[:, :3, 3]
    lo, hi = points.min(axis=0), points.max(axis=0)
    return OrbitCamera(yaw=25.0, pitch=12.0).frame(lo, hi, STILL[0] / STILL[1]), (lo, hi)


def _middle(clip) -> float:
    return 0.0 if clip is None else clip.start + 0.5 * max(clip.duration - clip.start, 0.0)


def _png(image: np.ndarray) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(image).save(buf, format="PNG", optimize=True)
    return buf.getvalue()


def _gif(frames: list[np.ndarray], seconds_per_frame: float) -> bytes:
    from PIL import Image

    images = [Image.fromarray(f).quantize(colors=128, method=Image.Quantize.MEDIANCUT) for f in frames]
    buf = io.BytesIO()
    duration = int(np.clip(seconds_per_frame * 1000, 40, 500))  # the clip's own pace, within what shows well
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], loop=0, duration=duration)
    return buf.getvalue()
