"""Bake what the engine plays (retargeted motion, blends, layers, IK, the shake, springs) into a glTF clip."""

from __future__ import annotations

from pathlib import Path

from ..errors import UsageError
from .common import add_load_arguments, load_model


def add_arguments(p):
    from .anim_options import add_animation_arguments

    p.add_argument("model")
    p.add_argument("--clip", default=None, help="clip name, index (default: the first, or the --motion clip)")
    p.add_argument("--time", type=float, default=0.0, help="the playback time the bake starts from when the "
                                                          "schedule has no start (default 0)")
    p.add_argument("--interp", default="auto", choices=["auto", "nearest", "linear", "cubic"])
    p.add_argument("--fps", type=float, default=30.0, help="keys per second (default 30)")
    p.add_argument("--seconds", dest="export_duration", type=float, default=None,
                   help="seconds baked (default: the schedule plays through once)")
    p.add_argument("--name", default=None,
                   help="the exported clip's name (default: the clip's; a graph file's stem; \"blend space\")")
    p.add_argument("--out", required=True, help="the .glb to write")
    add_animation_arguments(p)
    add_load_arguments(p)


def run(args) -> int:
    from ..io.gltf_export import write_model
    from ..options import engine_for
    from ..playback.bake import bake, export_times

    model = load_model(args.model, args)
    engine = engine_for(model, args, default_mode="once")
    times = export_times(engine, args.fps, args.export_duration)
    t, r, s, weights = bake(engine, times)
    name = args.name or _default_name(args, engine, float(times[0]))
    try:
        write_model(model, args.out, name, times - times[0], t, r, s, weights)
    except OSError as e:
        raise UsageError(f"cannot write {args.out}: {e.strerror or e}") from None
    print(f"wrote {args.out}: clip {name!r}, {len(times)} frames at {args.fps:g} fps, "
          f"{model.skeleton.joint_count} nodes")
    return 0


def _default_name(args, engine, t0: float) -> str:
    """The clip played; a graph's file stem or "blend space" (a blend of clips is none of them)."""
    if getattr(args, "graph", None) is not None:
        return Path(args.graph).stem
    if getattr(args, "blend_space", None) is not None:
        return "blend space"
    clip = engine.current_clip(t0)
    return clip.name if clip is not None else "rest"
