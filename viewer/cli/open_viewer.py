"""Open the interactive viewer on a model (the bundled character by default).

With no display (no $DISPLAY / $WAYLAND_DISPLAY) it renders the model headless
to out/<model>.png instead and prints the path.
"""

from __future__ import annotations

import os
from pathlib import Path

from . import UsageError


def add_arguments(p):
    import argparse

    from .anim_options import add_animation_arguments
    from .common import add_load_arguments

    p.add_argument("model", nargs="?", default=None, help="a .glb / .gltf file (default: the bundled character)")
    p.add_argument("--clip", default=None)
    p.add_argument("--time", type=float, default=0.0, help="start time (s)")
    p.add_argument("--paused", action="store_true", help="start paused")
    p.add_argument("--interp", default="auto", choices=["auto", "nearest", "linear", "cubic"])
    p.add_argument("--skinning", default=None, choices=["lbs", "dqs"])
    p.add_argument("--size", default=None, help="window size (default: the last session's, else 1280x720)")
    p.add_argument("--skeleton", action="store_true", help="start with the skeleton overlay")
    p.add_argument("--compare", action="store_true", help="start in the baked | shake | both layout")
    p.add_argument("--select", metavar="JOINT", help="select a bone (plots, heat map, layers)")
    p.add_argument("--heat-map", action="store_true", help="colour by the selected bone's weights")
    p.add_argument("--look", default=None, choices=["pbr", "fast"], help="pbr (default) or fast shading")
    p.add_argument("--tone-map", default=None, choices=["neutral", "aces"], help="pbr look: the tone map")
    p.add_argument("--exposure", type=float, default=None, help="pbr look: exposure in EV")
    p.add_argument("--no-panel", action="store_true", help="start with the panel hidden (Tab toggles it)")
    p.add_argument("--record", metavar="DIR", help="write every frame to DIR/frame_NNNNN.png")
    p.add_argument("--screenshot-dir", default="out", help="where F12 writes PNGs (default out/)")
    p.add_argument("--frames", type=int, default=0, help="quit after N frames (0: run until closed)")
    p.add_argument("--fixed-frames", action="store_true",
                   help="advance the animation exactly one fixed step per frame (deterministic runs)")
    p.add_argument("--no-session", action="store_true",
                   help="start clean: neither restore nor save ~/.config/viewer/session.json")
    p.add_argument("--msaa", type=int, default=None,
                   help="anti-aliasing samples per pixel in the window (0 or 1: off; default 4, off on llvmpipe)")
    p.add_argument("--still-msaa", type=int, default=None, metavar="SAMPLES",
                   help="where --msaa is off: samples for a frame that stays the same (paused, nothing "
                        "moving; default 4, 0: never)")
    p.add_argument("--layout-dump", metavar="FILE", help=argparse.SUPPRESS)  # widget rects, for the tests
    p.add_argument("--out", default=None, help="headless fallback: PNG path (default: out/<model>.png)")
    add_animation_arguments(p)
    add_load_arguments(p)


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def run(args) -> int:
    from .. import resources
    from .anim_options import engine_for
    from .common import load_model
    from .shot import parse_size

    if has_display():  # the last session's model when none is named
        from ..app import read_session

        read_session(args)
    if args.model is None:
        args.model = str(resources.bundled_character())
    if not has_display():
        return _headless(args)
    from ..app import window_size

    args.window_size = parse_size(window_size(args))
    model = load_model(args.model, args)
    engine = engine_for(model, args, default_mode="loop")
    engine.state.playing = not args.paused
    from ..render.window import WindowError

    try:
        from ..app import App

        app = App(model, engine.state, args)
    except WindowError as e:
        raise UsageError(str(e)) from None
    return app.run()


def _headless(args) -> int:
    import argparse

    from . import shot

    if args.out is None:
        out = Path("out").resolve()
        out.mkdir(exist_ok=True)
        args.out = str(out / (Path(args.model).stem + ".png"))
    print("no display: rendering headless instead (run under a desktop or xvfb-run for the window)")
    # every option the window lacks at shot's own default: one source of defaults
    parser = argparse.ArgumentParser()
    shot.add_arguments(parser)
    for name, value in vars(parser.parse_args([args.model])).items():
        if getattr(args, name, None) is None:
            setattr(args, name, value)
    return shot.run(args)
