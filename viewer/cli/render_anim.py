"""Render a frame sequence headless: a folder of PNGs or an animated GIF."""

from __future__ import annotations

from pathlib import Path

from . import UsageError
from .shot import add_view_arguments, open_view, prepare


def add_arguments(p):
    add_view_arguments(p)
    p.add_argument("--frames", type=int, default=60)
    p.add_argument("--fps", type=float, default=30.0)
    p.add_argument("--out", required=True, help="a folder (frame_0000.png ...) or a .gif file")


def run(args) -> int:
    from .anim_options import engine_for

    if args.frames < 1 or args.fps <= 0:
        raise UsageError("--frames must be >= 1 and --fps > 0")
    model, clip, size, camera, options, ground = prepare(args)
    engine = engine_for(model, args, default_mode="loop")
    out = Path(args.out)
    gif = out.suffix.lower() == ".gif"
    if not gif:
        out.mkdir(parents=True, exist_ok=True)
    with open_view(model, size, args) as view:  # released on the way out, an error included
        images = _frames(args, engine, view, camera, options, ground, out if not gif else None)
    if gif:
        images[0].save(out, save_all=True, append_images=images[1:], duration=int(round(1000 * (1.0 / args.fps))),
                       loop=0, optimize=False)
    print(f"{out}: {args.frames} frames at {args.fps:g} fps")
    return 0


def _frames(args, engine, view, camera, options, ground, folder: Path | None) -> list:
    """Each frame rendered: saved into ``folder`` as it comes, or returned (for the GIF)."""
    import numpy as np
    from PIL import Image

    from ..playback.controller import Clock
    from ..playback.motion_layers import follow_camera

    dt = 1.0 / args.fps
    # the first frame settles springs from 0 like `pose`; then the clock's real-time steps of 1/fps
    clock = Clock(engine)
    pose = engine.evaluate(engine.state.time)
    images = []
    followed = None
    for k in range(args.frames):
        if k:
            pose = clock.tick(dt)
        followed = follow_camera(camera, engine, pose, followed)  # --follow: the camera keeps the hips in view
        image = Image.fromarray(np.ascontiguousarray(view.render(pose, camera, options, ground=ground)))
        if folder is None:
            images.append(image)
        else:
            image.save(folder / f"frame_{k:04d}.png", compress_level=1)
    return images
