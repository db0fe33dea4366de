"""A blend space per character for `viewer crowd` and `viewer bench` (the CPU bench): the same
--blend-space / --param / --sync as everywhere, through the compiled kernel's K clip slots.

Each character gets its own input: --param X[:Y] gives every one the same (a number), otherwise
they are spread over the space (uniform within each axis's range, from --seed), so one crowd
shows the whole space at once. Each plays on its own clock; anim/crowd_blend.py fills the (N, K)
weights (held inputs: computed once) and the synced clip times every frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from . import UsageError


def add_arguments(g):
    """The crowd's flags (bench has them from the animation options)."""
    g.add_argument("--blend-space", metavar="CLIP@X[,...] | CLIP@X:Y[,...]", default=None,
                   help="every character plays this blend space at its own input (instead of --clip)")
    g.add_argument("--param", metavar="X[:Y]", default=None,
                   help="every character's input (default: spread over the space, from --seed)")
    g.add_argument("--sync", default=None, choices=["none", "phase", "markers"],
                   help="keep each character's blended clips in step (default phase)")


@dataclass
class BlendSetup:
    player: object  # playback.state_machine.BlendPlayer: the space, its clips and tracks (markers found)
    blend: object  # anim.crowd_blend.CrowdBlend

    @property
    def clips(self) -> list:
        return list(self.player.clips)


def setup(args, model) -> BlendSetup:
    """The blend space of --blend-space / --sync on ``model``, with every clip name checked."""
    from ..anim.crowd_blend import CrowdBlend
    from ..options import blend_space_graph
    from ..playback.engine import Engine, EngineError
    from ..playback.state import AnimState

    doc = blend_space_graph(args.blend_space, getattr(args, "sync", "phase") or "phase")
    try:
        playback = Engine(model, AnimState(graph=doc)).graph()
    except EngineError as e:
        raise ModelError(model.path, str(e)) from None
    player = playback.build(playback.graph.root)
    return BlendSetup(player, CrowdBlend(player.space, list(player.group.tracks), player.spec.sync))


def inputs(args, s: BlendSetup, n: int) -> np.ndarray:
    """(N, D) each character's input: --param for all, or spread over the axes from --seed."""
    axes = s.player.spec.axes
    if getattr(args, "param", None) is not None:
        parts = str(args.param).split(":")
        try:
            values = [float(v) for v in parts]
        except ValueError:
            values = []
        if len(values) != len(axes) or not np.all(np.isfinite(values)):
            raise UsageError(f"--param {args.param!r}: a crowd takes {'X' if len(axes) == 1 else 'X:Y'} "
                             "(a number per axis; keys over time are for one character)")
        return np.tile(np.array(values, np.float64), (n, 1))
    rng = np.random.default_rng(getattr(args, "seed", 0))
    return np.stack([rng.uniform(a.min, a.max, n) for a in axes], axis=1)


def animation(args, model, layout, shake, unit: float):
    """anim.crowd_blend.BlendAnimation for build_crowd (the kernel's K slots, or the reference)."""
    from ..anim.crowd_blend import BlendAnimation

    s = setup(args, model)
    try:
        return BlendAnimation(model.skeleton, model.skins[0], s.blend, s.clips, inputs(args, s, layout.count),
                              layout, shake, unit, backend=args.backend, threads=args.threads, interp=args.interp)
    except ValueError as e:
        raise UsageError(f"--threads: {e}") from None
    except ImportError as e:
        raise UsageError(f"--backend numba: numba is not importable ({e})") from None


@dataclass
class BlendTask:
    """The CPU bench's task (cli/bench_task.CrowdTask's shake, skin, model) with a blend space."""

    base: object  # CrowdTask
    setup: BlendSetup
    spec: str

    def __getattr__(self, name):
        return getattr(self.base, name)

    @property
    def clip_a(self):
        return self.setup.clips[0]

    @property
    def clip_b(self):
        return self.setup.clips[-1]

    def describe(self) -> dict:
        d = self.base.describe()
        d.update(clip_a=f"blend space {self.spec}", clip_b=f"{len(self.setup.clips)} slots",
                 weight=f"sync {self.setup.player.spec.sync}", slots=len(self.setup.clips))
        return d


def run_bench(args) -> int:
    """`viewer bench --blend-space ...`: N characters each at its own input, K clip slots per frame
    through one prepared kernel call: sync times and weights in, palettes out, timed per frame."""
    from ..anim.crowd import CrowdPipeline
    from .bench import _report_cpu
    from .bench_task import STAGGER, CrowdTask, kernel_set_up, time_frames
    from .crowd_options import polite_thread_pool

    polite_thread_pool()
    if args.instances < 1:
        raise UsageError("--instances must be at least 1")
    base = CrowdTask.from_args(args)
    task = BlendTask(base, setup(args, base.model), args.blend_space)
    skel = base.model.skeleton
    with kernel_set_up():
        pipe = CrowdPipeline.mixing(skel, base.skin, task.setup.clips, base.modifiers, base.shake.trans,
                                    base.shake.rot, base.unit, args.backend, threads=args.threads, interp=args.interp)
    n = args.instances
    call = pipe.prepare(n)
    weights = task.setup.blend.weights(inputs(args, task.setup, n))
    call.weights[...] = weights
    offsets = np.arange(n) * STAGGER
    strength = 0.0 if base.shake_label == "none" else base.shake.amplitude * (1.0 - base.shake.fade)

    def frame(k):
        clock = args.time + k * args.speed / args.fps + offsets
        call.times[...] = task.setup.blend.times(clock, weights)
        np.multiply(np.cos(clock * base.shake.speed), strength, out=call.shake)
        return call()

    return _report_cpu(args, task, pipe, time_frames(frame, args.warmup, args.frames))
