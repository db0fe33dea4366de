"""Render one frame headless to a PNG (EGL; no display or GPU needed)."""

from __future__ import annotations

from ..errors import ModelError
from . import UsageError
from .common import load_model, resolve_clip


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--size {text!r}: expected WIDTHxHEIGHT, e.g. 1280x720") from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise UsageError(f"--size {text!r}: each side must be 16 to 8192 pixels")
    return w, h


def parse_rgb(text: str) -> tuple[float, float, float]:
    t = text.strip()
    try:
        if t.startswith("#") and len(t) == 7:
            return tuple(int(t[i:i + 2], 16) / 255 for i in (1, 3, 5))
        vals = [float(v) for v in t.split(",")]
    except ValueError:
        vals = []
    if len(vals) != 3:
        raise UsageError(f"--background {text!r}: expected R,G,B in 0..1 or #rrggbb")
    if max(vals) > 1.0:
        vals = [v / 255 for v in vals]
    return tuple(vals)


def add_view_arguments(p):
    p.add_argument("model")
    p.add_argument("--clip", default=None, help="clip name or index, or 'none' (default: the first)")
    p.add_argument("--time", type=float, default=0.0)
    p.add_argument("--interp", default="auto", choices=["auto", "nearest", "linear", "cubic"])
    p.add_argument("--size", default="1280x720")
    p.add_argument("--yaw", type=float, default=25.0, help="degrees about the vertical (0: front)")
    p.add_argument("--pitch", type=float, default=12.0)
    p.add_argument("--distance", type=float, default=None, help="default: frame the animated bounds")
    p.add_argument("--background", default="0.15,0.16,0.19")
    p.add_argument("--skeleton", action="store_true", help="draw the bones over the mesh")
    p.add_argument("--no-grid", action="store_true")
    p.add_argument("--skinning", default="lbs", choices=["lbs", "dqs"])
    p.add_argument("--max-influences", type=int, default=8, choices=range(1, 9), metavar="{1..8}")
    p.add_argument("--cpu-skinning", action="store_true", help="skin with the CPU reference")
    p.add_argument("--msaa", type=int, default=4, help="samples per pixel (0 or 1: off)")
    p.add_argument("--palette", default="auto", choices=["auto", "ubo", "texture"],
                   help="bone palette storage (default: a uniform block while it fits)")
    p.add_argument("--skin-pass", default="prepass", choices=["prepass", "direct"],
                   help="skin once per vertex into a buffer, then draw (default), or in the draw")
    p.add_argument("--look", default="pbr", choices=["pbr", "fast"],
                   help="pbr: glTF's metallic-roughness BRDF in a studio's image-based light, tone mapped, "
                        "with a ground shadow (default); fast: key + fill + ambient")
    p.add_argument("--tone-map", default="neutral", choices=["neutral", "aces"],
                   help="pbr look: Khronos PBR Neutral (default) or ACES")
    p.add_argument("--exposure", type=float, default=0.0, help="pbr look: exposure in EV (stops)")
    p.add_argument("--no-shadow", action="store_true", help="pbr look: no ground shadow")
    from .anim_options import add_animation_arguments
    from .common import add_load_arguments

    add_animation_arguments(p)
    add_load_arguments(p)


def add_arguments(p):
    add_view_arguments(p)
    p.add_argument("--out", default="shot.png")


def prepare(args):
    """Model, clip, camera, options and ground shared by shot, bench and render-anim."""
    from ..api import camera_for
    from ..render.renderer import RenderOptions

    size = parse_size(args.size)
    model = load_model(args.model, args)
    clip = resolve_clip(model, args.clip)
    if args.distance is not None and args.distance <= 0:
        raise UsageError("--distance must be positive")
    camera, (lo, hi) = camera_for(model, clip, size, args.yaw, args.pitch, args.distance, args.interp)
    options = RenderOptions(skinning=args.skinning, max_influences=args.max_influences,
                            cpu_skinning=args.cpu_skinning, skeleton=args.skeleton, skin_pass=args.skin_pass,
                            grid=not args.no_grid, background=parse_rgb(args.background), look=args.look,
                            tone_map=args.tone_map, exposure=args.exposure, shadow=not args.no_shadow)
    return model, clip, size, camera, options, (lo, hi)


def open_view(model, size, args):
    from ..render.context import ContextError
    from ..render.headless import HeadlessView

    try:
        # textures no larger than the image: one frame of a whole character cannot show more
        return HeadlessView(model, size, samples=args.msaa, palette=args.palette,
                            max_texture_size=max(256, 1 << (max(size) - 1).bit_length() - 1))
    except ContextError as e:
        raise UsageError(str(e)) from None
    except ValueError as e:
        raise ModelError(model.path, str(e)) from None


def run(args) -> int:
    import dataclasses

    from .. import api
    from ..options import AnimationOptions
    from ..render.offscreen import save_png

    model, clip, size, camera, options, ground = prepare(args)  # checks the options first
    anim = AnimationOptions.from_args(args)
    with api.Character(model) as character:  # its GPU upload released once the frame is read
        pose = character.pose(options=anim)
        rgb = api.render(character, pose, size, args.yaw, args.pitch, args.distance, msaa=args.msaa,
                         palette=args.palette, **dataclasses.asdict(options))
    try:
        save_png(rgb, args.out)
    except OSError as e:
        raise UsageError(f"cannot write {args.out}: {e.strerror or e}") from None
    print(args.out)
    return 0
