"""Bake what the engine plays (retargeted motion, blends, layers, IK, the shake, springs) into a glTF clip."""

from __future__ import annotations

import numpy as np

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
    p.add_argument("--name", default=None, help="the exported clip's name (default: the clip's)")
    p.add_argument("--out", required=True, help="the .glb to write")
    add_animation_arguments(p)
    add_load_arguments(p)


def bake(engine, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Local T (F,J,3), R (F,J,4), S (F,J,3) of the engine's final world matrices at ``times``:
    everything the engine adds on top of the clips (IK, the shake, springs) is in them."""
    from ..anim import quat
    from ..anim.transform import decompose

    skel = engine.model.skeleton
    world = np.concatenate([engine.pose_at(float(t)).world for t in times])  # (F, J, 4, 4)
    parent_world = np.where((skel.parents >= 0)[None, :, None, None], world[:, np.maximum(skel.parents, 0)],
                            np.eye(4))
    local = np.linalg.inv(parent_world) @ world
    t, r, s = decompose(local)
    flips = np.sum(r[1:] * r[:-1], axis=-1) < 0  # keys on one hemisphere: LINEAR slerps the short way
    sign = np.concatenate([np.ones((1, r.shape[1])), np.where(np.cumsum(flips, axis=0) % 2, -1.0, 1.0)])
    return t, quat.normalize(r * sign[..., None]), s


def export_times(engine, fps: float, duration: float | None) -> np.ndarray:
    if fps <= 0:
        raise UsageError("--fps must be positive")
    a, b = engine.span()
    if duration is not None:
        if duration <= 0:
            raise UsageError("--seconds must be positive")
        a, b = (a if np.isfinite(a) else 0.0), (a if np.isfinite(a) else 0.0) + duration
    if not (np.isfinite(a) and np.isfinite(b)) or b <= a:
        return np.array([0.0 if not np.isfinite(a) else a])
    n = int(round((b - a) * fps)) + 1
    return np.linspace(a, b, max(n, 2))


def run(args) -> int:
    from ..options import engine_for
    from .export_gltf import write_model

    model = load_model(args.model, args)
    engine = engine_for(model, args, default_mode="once")
    times = export_times(engine, args.fps, args.export_duration)
    t, r, s = bake(engine, times)
    clip = engine.current_clip(float(times[0]))
    name = args.name or (clip.name if clip is not None else "rest")
    try:
        write_model(model, args.out, name, times - times[0], t, r, s)
    except OSError as e:
        raise UsageError(f"cannot write {args.out}: {e.strerror or e}") from None
    print(f"wrote {args.out}: clip {name!r}, {len(times)} frames at {args.fps:g} fps, "
          f"{model.skeleton.joint_count} nodes")
    return 0
