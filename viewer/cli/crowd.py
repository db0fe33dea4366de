"""A crowd of one model: a window, a shot (--out X.png) or frames (--frames F --out DIR|X.gif).

Every character has its own clip, phase, speed and shake (seeded); all of them are posed by the
batched kernel, culled by their bounds on the CPU and drawn with one palette texture and
instanced passes (viewer/render/crowd_renderer.py).
"""

from __future__ import annotations

import time
from pathlib import Path

from . import UsageError
from .crowd_options import add_crowd_arguments, build_crowd
from .shot import parse_rgb, parse_size


def add_arguments(p):
    p.add_argument("model")
    add_crowd_arguments(p)
    p.add_argument("--time", type=float, default=0.0, help="the crowd clock at the first frame")
    p.add_argument("--interp", default="auto", choices=["auto", "nearest", "linear", "cubic"])
    p.add_argument("--shake", metavar="PRESET|FILE.json", help="the shake (default arm-shake), seeded per character")
    p.add_argument("--shake-set", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--size", default="1280x720")
    p.add_argument("--yaw", type=float, default=25.0)
    p.add_argument("--pitch", type=float, default=25.0)
    p.add_argument("--distance", type=float, default=None, help="default: frame the whole crowd")
    p.add_argument("--background", default="0.15,0.16,0.19")
    p.add_argument("--no-grid", action="store_true")
    p.add_argument("--msaa", type=int, default=4)
    p.add_argument("--out", default=None, help="a PNG (one frame; with --frames the last), or with --frames "
                                               "a folder or a .gif; none: open a window")
    p.add_argument("--frames", type=int, default=None,
                   help="frames to write with --out; in the window: run that many (1/60 s steps) and quit")
    p.add_argument("--snapshot", metavar="PNG", help="window: write its last frame (with --frames)")
    p.add_argument("--fps", type=float, default=30.0)


def camera_for(args, crowd, aspect: float):
    import numpy as np

    from ..render.camera import OrbitCamera

    camera = OrbitCamera(yaw=args.yaw, pitch=args.pitch).frame(crowd.lo, crowd.hi, aspect, margin=0.72)
    if args.distance is not None:
        if args.distance <= 0:
            raise UsageError("--distance must be positive")
        camera.distance = args.distance
        span = float(np.ptp(crowd.hi - crowd.lo))
        camera.near, camera.far = args.distance * 0.01, args.distance * 4 + span * 2
    return camera


def options_for(args):
    from ..render.renderer import RenderOptions

    return RenderOptions(grid=not args.no_grid, background=parse_rgb(args.background))


def pose_visible(crowd, camera, size, now: float, lod_pixels: float):
    """(visible indices nearest first, their palettes, how many get the full mesh, seconds spent):
    culling, the level of detail, then the kernel on the visible only."""
    start = time.perf_counter()
    visible = crowd.visible(camera.view_projection(size[0] / size[1]))
    visible, near = crowd.by_detail(visible, camera, size[1], lod_pixels)
    palettes = crowd.animation.palettes(now, visible)
    return visible, palettes, near, time.perf_counter() - start


def run(args) -> int:
    from .common import load_model

    size = parse_size(args.size)
    if args.frames is not None and (args.frames < 1 or args.fps <= 0):
        raise UsageError("--frames must be >= 1 (and --fps > 0)")
    model = load_model(args.model)
    crowd = build_crowd(args, model)
    if args.out is None:
        from ..crowd_app import CrowdApp
        from ..render.window import WindowError

        try:
            return CrowdApp(crowd, args, size, camera_for(args, crowd, size[0] / size[1]), options_for(args)).run()
        except WindowError as e:
            raise UsageError(str(e)) from None
    return write_frames(args, crowd, size)


def write_frames(args, crowd, size) -> int:
    import numpy as np
    from PIL import Image

    from ..errors import ModelError
    from ..render.context import ContextError
    from ..render.crowd_renderer import HeadlessCrowd

    aspect = size[0] / size[1]
    camera, options = camera_for(args, crowd, aspect), options_for(args)
    try:
        view = HeadlessCrowd(crowd.model, size, crowd.count, args.msaa,
                             max_texture_size=max(256, 1 << (max(size) - 1).bit_length() - 1),
                             lod=args.lod_pixels > 0)
    except ContextError as e:
        raise UsageError(str(e)) from None
    except ValueError as e:
        raise ModelError(crowd.model.path, str(e)) from None
    out = Path(args.out)
    frames = args.frames or 1
    gif = out.suffix.lower() == ".gif"
    last_only = out.suffix.lower() == ".png"  # --frames F --out X.png: run F frames, keep the last (soaks)
    if args.frames is not None and not gif and not last_only:
        out.mkdir(parents=True, exist_ok=True)
    images = []
    for k in range(frames):
        visible, palettes, near, _ = pose_visible(crowd, camera, size, args.time + k / args.fps, args.lod_pixels)
        view.draw(palettes, camera, options, (crowd.lo, crowd.hi), near)
        image = Image.fromarray(np.ascontiguousarray(view.read_rgb()))
        if last_only:
            if k == frames - 1:
                _save(image, out)
        elif gif:
            images.append(image)
        else:
            image.save(out / f"frame_{k:04d}.png", compress_level=1)
    if gif:
        images[0].save(out, save_all=True, append_images=images[1:], duration=int(round(1000 / args.fps)), loop=0)
    view.release()
    print(f"{out}: {crowd.count} instances, {len(visible)} visible ({near} full detail)"
          + (f", {frames} frames" if args.frames else ""))
    return 0


def _save(image, out: Path):
    try:
        image.save(out, compress_level=1)
    except OSError as e:
        raise UsageError(f"cannot write {out}: {e.strerror or e}") from None
