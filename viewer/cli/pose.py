"""Evaluate a pose at one time and write it to .npz (joints, matrices, skinned vertices)."""

from __future__ import annotations

import numpy as np

from . import UsageError
from .common import add_load_arguments, load_model, resolve_clip


def add_arguments(p):
    from .anim_options import add_animation_arguments

    p.add_argument("model")
    p.add_argument("--clip", default=None, help="clip name, index, or 'none' for the rest pose "
                                                 "(default: the first clip)")
    p.add_argument("--time", type=float, default=0.0, help="seconds (default 0)")
    p.add_argument("--interp", default="auto", choices=["auto", "nearest", "linear", "cubic"])
    p.add_argument("--out", required=True, help="the .npz file to write")
    add_animation_arguments(p)
    add_load_arguments(p)


def pose_arrays(model, clip, time: float, mode: str = "auto") -> dict:
    """The npz arrays for one clip at one time (no blending or procedural layers)."""
    from ..anim.pose import evaluate

    return arrays_from_pose(model, evaluate(model.skeleton, model.skins, clip, [time], mode))


def arrays_from_pose(model, pose) -> dict:
    from ..api import pose_arrays as arrays

    return arrays(model, pose)


def run(args) -> int:
    from ..api import Character
    from ..options import AnimationOptions, engine_for

    model = load_model(args.model, args)
    clip = resolve_clip(model, args.clip)
    options = AnimationOptions.from_args(args)
    arrays = dict(Character(model).pose(options=options).arrays)
    if options.graph is not None:  # a graph's base: the clip weighing most at --time
        clip = engine_for(model, options).current_clip(options.time)
    arrays["time"] = np.float64(args.time)
    arrays["clip"] = np.array(clip.name if clip is not None else "")
    try:
        np.savez(args.out, **arrays)
    except OSError as e:
        raise UsageError(f"cannot write {args.out}: {e.strerror or e}") from None
    print(f"wrote {args.out}: {len(arrays['joint_names'])} joints, "
          f"{len(arrays['positions'])} posed vertices, clip "
          f"{clip.name if clip else 'none'!r} at {args.time:g} s")
    return 0
