"""A crowd from command-line options, shared by `viewer crowd` (window, shot, frames) and
`viewer bench --render --instances N`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ModelError
from . import UsageError


def polite_thread_pool():
    """OpenMP workers that spin briefly after a frame, then sleep (unless OMP_WAIT_POLICY or
    GOMP_SPINCOUNT are set).

    Set before numba loads its OpenMP layer. Workers that spin for ever win a little on an idle
    machine but, where cores are shared (llvmpipe's rasteriser threads, other programs), a frame
    waits for a worker the scheduler has pushed aside: 1000 CesiumMan at 2 threads on a loaded
    2-core machine measured 850-1470 ns/joint spinning, 260-320 passive. Workers that sleep at
    once pay a wake-up every frame instead: on a quiet machine 58-73 ns/joint, against 43-54 with
    a spin of 300000 polls (a fraction of a millisecond) before sleeping.
    """
    import os

    if "OMP_WAIT_POLICY" not in os.environ:  # a policy the user chose is kept as it is
        os.environ["OMP_WAIT_POLICY"] = "PASSIVE"
        # a spin pays only where a core is free: with more runnable threads than cores, the frame's
        # last range waited on a spinning thread (2 threads at a load of 5: 600-700 ns/joint, 90-170
        # with no spin, AMD EPYC 2 cores)
        busy = os.getloadavg()[0] > len(os.sched_getaffinity(0)) + 1 if hasattr(os, "sched_getaffinity") else False
        os.environ.setdefault("GOMP_SPINCOUNT", "0" if busy else "300000")


def add_crowd_arguments(p, clip: bool = True):
    g = p.add_argument_group("crowd")
    g.add_argument("--instances", type=int, default=100, help="characters (default 100)")
    g.add_argument("--seed", type=int, default=0, help="seeds places, clips, phases, speeds and shakes")
    g.add_argument("--spacing", type=float, default=None, help="grid step in model units (default: from the bounds)")
    g.add_argument("--scatter", action="store_true", help="scatter over the grid's area instead of a grid")
    if clip:
        g.add_argument("--clip", action="append", default=None, metavar="CLIP",
                       help="a clip the crowd plays (repeatable; default: every clip)")
    g.add_argument("--no-shake", action="store_true", help="no shake on anyone")
    from .crowd_blend import add_arguments as add_blend_arguments

    add_blend_arguments(g)  # --blend-space / --param / --sync: a blend space per character
    add_lod_argument(g)
    g.add_argument("--threads", type=int, default=None, help="pose kernel threads (default: every core)")
    g.add_argument("--backend", default="auto", choices=["auto", "numpy", "numba"])


def add_lod_argument(g):
    g.add_argument("--lod-pixels", type=float, default=150.0, metavar="PX",
                   help="characters smaller than this on screen use the coarse mesh (default 150; 0: never)")


@dataclass
class Crowd:
    model: object
    animation: object  # viewer.anim.crowd_scene.CrowdAnimation
    centers: np.ndarray  # (N, 3) bounding-sphere centres
    radius: float
    lo: np.ndarray  # the crowd's bounds, for the camera and the grid
    hi: np.ndarray

    @property
    def count(self) -> int:
        return len(self.centers)

    def visible(self, view_proj: np.ndarray) -> np.ndarray:
        from ..anim.crowd_layout import cull

        return cull(view_proj, self.centers, self.radius)

    def by_detail(self, index: np.ndarray, camera, height_px: int, min_px: float) -> tuple[np.ndarray, int]:
        """``index`` nearest first and how many get the full mesh (all of them when min_px is 0)."""
        from ..anim.crowd_layout import split_by_detail

        if min_px <= 0:
            return index, len(index)
        return split_by_detail(index, self.centers, self.radius, camera.eye(), camera.fov_y, height_px, min_px)


def _clips(model, keys) -> list:
    if isinstance(keys, str):
        keys = [keys]
    if not keys:
        return list(model.clips)
    try:
        return [model.clip(k) for k in keys]
    except KeyError as e:
        raise ModelError(model.path, e.args[0]) from None


def _shake(args):
    """ShakeParams from --shake / --shake-set (default: arm-shake); None with --no-shake."""
    from ..playback.state import load_shake, preset_names, set_shake_param, shake_from_preset

    if getattr(args, "no_shake", False):
        return None
    name = getattr(args, "shake", None) or "arm-shake"
    try:
        if name in preset_names():
            shake = shake_from_preset(name)
        elif name.endswith(".json") or Path(name).exists():
            shake = load_shake(name)
        else:
            raise UsageError(f"--shake {name!r}: not a preset ({', '.join(preset_names())}) or a JSON file")
        for kv in getattr(args, "shake_set", None) or []:
            key, sep, value = kv.partition("=")
            if not sep:
                raise UsageError(f"--shake-set {kv!r}: expected KEY=VALUE")
            set_shake_param(shake, key.strip(), value.strip(), "--shake-set")
    except ValueError as e:
        raise UsageError(f"--shake: {e}") from None
    return shake


def build_crowd(args, model) -> Crowd:
    from ..anim.bounds import animated_bounds
    from ..anim.crowd_layout import CrowdLayout, sphere, world_centers
    from ..anim.crowd_scene import CrowdAnimation, CrowdShake
    from ..playback.engine import Engine, EngineError

    polite_thread_pool()
    if not 1 <= args.instances <= 16384:
        raise UsageError("--instances must be 1 to 16384")
    if not model.skins or not model.clips:
        raise ModelError(model.path, "a crowd needs a skinned model with at least one clip")
    blending = getattr(args, "blend_space", None) is not None
    for flag in ("sync", "param"):  # as everywhere else: a blend space's option without one is refused
        if not blending and getattr(args, flag, None) is not None:
            raise UsageError(f"--{flag} needs --blend-space")
    if blending:
        from . import crowd_blend

        clips = crowd_blend.setup(args, model).clips
    else:
        clips = _clips(model, args.clip)
    engine = Engine(model)
    shake = _shake(args)
    try:
        mods = engine.shake_modifiers(shake) if shake is not None else np.zeros(model.skeleton.joint_count)
    except EngineError as e:
        raise ModelError(model.path, str(e)) from None
    boxes = [animated_bounds(model, c, mode=args.interp) for c in clips]
    lo, hi = np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
    spacing = args.spacing or 1.4 * float(max(hi[0] - lo[0], hi[2] - lo[2], 0.4 * (hi[1] - lo[1])))
    if spacing <= 0:
        raise UsageError("--spacing must be positive")
    layout = CrowdLayout.seeded(args.instances, len(clips), spacing, args.seed, args.scatter, shake is not None)
    crowd_shake = CrowdShake(modifiers=mods, trans=shake.trans if shake else (0, 0, 0),
                             rot=shake.rot if shake else (0, 0, 0), speed=shake.speed if shake else 0.0,
                             amplitude=shake.amplitude * (1 - shake.fade) if shake else 0.0)
    try:
        if blending:
            animation = crowd_blend.animation(args, model, layout, crowd_shake, engine.unit)
        else:
            animation = CrowdAnimation(model.skeleton, model.skins[0], clips, layout, crowd_shake, engine.unit,
                                       backend=args.backend, threads=args.threads, interp=args.interp)
    except ValueError as e:
        raise UsageError(f"--threads: {e}") from None
    except ImportError as e:
        raise UsageError(f"--backend numba: numba is not importable ({e})") from None
    center, radius = sphere(lo, hi)
    radius *= 1.15  # the shake moves limbs past the baked bounds
    centers = world_centers(layout, center)
    ground_lo = np.array([centers[:, 0].min() - radius, lo[1], centers[:, 2].min() - radius])
    ground_hi = np.array([centers[:, 0].max() + radius, hi[1], centers[:, 2].max() + radius])
    return Crowd(model=model, animation=animation, centers=centers, radius=radius, lo=ground_lo, hi=ground_hi)
