"""`viewer crowd` in a soak: N frames of one crowd in one process, resident memory sampled.

In the window (the real CrowdApp: glfw, the panel, its frame loop at 1/60 s steps as with
`--frames`) where a display is available (tools/soak_window.display starts a private Xvfb), or
headless (the loop of `viewer crowd --frames F --out X.png`: pose the visible, draw, read back)
with ``window=False``. Nothing is written per frame.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from tools.soak_milestones import Milestones


def build(model: Path, options: list[str]):
    """(args, crowd) as `viewer crowd MODEL OPTIONS...` builds them."""
    from viewer.cli import crowd as crowd_cli
    from viewer.cli.common import load_model
    from viewer.cli.crowd_options import build_crowd

    p = argparse.ArgumentParser()
    crowd_cli.add_arguments(p)
    args = p.parse_args([str(model), *options])
    return args, build_crowd(args, load_model(args.model))


def _window_frames(args, crowd, size):
    from viewer.cli.crowd import camera_for, options_for
    from viewer.crowd_app import CrowdApp

    app = CrowdApp(crowd, args, size, camera_for(args, crowd, size[0] / size[1]), options_for(args))

    def frame(_k: int) -> None:
        app.frame(1 / 60)

    return frame, app.shutdown


def _headless_frames(args, crowd, size):
    from viewer.cli.crowd import camera_for, options_for, pose_visible
    from viewer.render.crowd_renderer import HeadlessCrowd

    camera, options = camera_for(args, crowd, size[0] / size[1]), options_for(args)
    view = HeadlessCrowd(crowd.model, size, crowd.count, args.msaa, lod=args.lod_pixels > 0)

    def frame(k: int) -> None:
        _, palettes, near, _ = pose_visible(crowd, camera, size, args.time + k / args.fps, args.lod_pixels)
        view.draw(palettes, camera, options, (crowd.lo, crowd.hi), near)
        view.read_rgb()

    return frame, view.release


def crowd_soak(model: Path, frames: int, warmup: int, rss_mb, window: bool, instances: int = 100,
               size: tuple[int, int] = (320, 180), every: int = 1000) -> tuple[float, float]:
    """RSS (MB) after ``warmup`` frames and after all ``frames``."""
    from viewer.cli.shot import parse_size

    w, h = size
    args, crowd = build(model, ["--instances", str(instances), "--size", f"{w}x{h}", "--frames", str(frames),
                                "--msaa", "0"])
    size = parse_size(args.size)
    frame, close = (_window_frames if window else _headless_frames)(args, crowd, size)
    marks = Milestones(rss_mb, warmup, every, "frames")
    try:
        for k in range(frames):
            frame(k)
            marks.step(k)
    finally:
        close()
    return marks.warm, marks.final()
