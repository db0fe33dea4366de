"""The CPU bench's crowd task from the command line's animation options.

Every instance plays --clip (default: the first clip) blended with a second clip at its own
staggered time, with the shake, down to float32 palettes: the same task as ozz-animation's
benchmark (tools/peer_bench). The options that task can carry are honoured:

  --clip A            the first clip
  --blend B:W         B at the fixed weight W (instead of the default oscillating cross-fade)
  --crossfade B       B fades in over --duration from --at, on each instance's own clock
  (neither)           the model's second clip, or A itself half a cycle later, with each instance
                      at its own moment of a slow cross-fade: 0.5 + 0.5 sin(0.8 t + i)
  --interp, --speed, --loop, --time    as everywhere
  --shake / --shake-set                the shake (default: arm-shake on every joint); --no-shake

The rest (--then, --layer, --additive, --trigger, --bumps, --noise, --spring, --warp) is not
part of the batched kernel and is refused with one line rather than silently ignored.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from . import UsageError

STAGGER = 0.137  # seconds between neighbouring instances' clocks
UNSUPPORTED = (("then", "--then"), ("layer", "--layer"), ("additive", "--additive"), ("trigger", "--trigger"),
               ("bumps", "--bumps"), ("noise", "--noise"), ("spring", "--spring"), ("warp", "--warp"))


def refuse_unsupported(args, command: str = "bench"):
    for attr, flag in UNSUPPORTED:
        value = getattr(args, attr, None)
        if value not in (None, False, []):
            raise UsageError(f"{command}: {flag} is not part of the batched crowd kernel (two clips blended, "
                             "then the shake); `viewer shot` and the window evaluate it")
    if getattr(args, "blend", None) and getattr(args, "crossfade", None):
        raise UsageError(f"{command}: --blend and --crossfade both choose the second clip: give one")


@dataclass
class CrowdTask:
    model: object
    skin: object
    clip_a: object
    clip_b: object
    weight: tuple  # ("oscillate",) | ("fixed", W) | ("crossfade", at, duration)
    shake: object  # ShakeParams
    shake_label: str
    modifiers: np.ndarray
    unit: float
    mode: str  # loop | once | pingpong

    @classmethod
    def from_args(cls, args) -> CrowdTask:
        from ..options import AnimationOptions, engine_for
        from ..playback.state import shake_from_preset
        from .common import load_model, resolve_clip

        refuse_unsupported(args)
        model = load_model(args.model, args)
        if not model.clips:
            raise ModelError(model.path, "the CPU bench needs a model with at least one clip")
        clip_a = resolve_clip(model, args.clip)
        if clip_a is None:
            raise UsageError("bench: --clip none leaves nothing to sample")
        options = AnimationOptions.from_args(args)
        engine = engine_for(model, options, default_mode="loop")  # checks clip and bone names
        mix = options.mix
        if mix.blend is not None:
            name, w = mix.blend
            clip_b, weight = engine.clip(name), ("fixed", float(w))
        elif mix.crossfade:
            clip_b, weight = engine.clip(mix.crossfade), ("crossfade", mix.at, mix.duration)
        else:
            clip_b = model.clips[1] if len(model.clips) > 1 and clip_a is not model.clips[1] else \
                (model.clips[0] if clip_a is not model.clips[0] else clip_a)
            weight = ("oscillate",)
        st = engine.state
        if getattr(args, "no_shake", False):
            shake, label, mods = st.shake, "none", np.zeros(model.skeleton.joint_count)
        elif st.shake_enabled:
            shake = st.shake
            label, mods = f"{shake.type} ({shake.bone or 'every joint'})", engine.shake_modifiers(shake)
        else:
            from ..anim.procedural import shake_modifiers

            shake = shake_from_preset("arm-shake")  # the benchmark's task: the whole skeleton
            label = "arm-shake (every joint)"
            mods = shake_modifiers(model.skeleton, None, shake.attenuation)
        if model.skins:
            skin = model.skins[0]
        else:  # a bare skeleton (BVH): the palette its bone figure is drawn with
            from ..render.bone_figure import skeleton_skin

            skin = skeleton_skin(model.skeleton)
        return cls(model=model, skin=skin, clip_a=clip_a, clip_b=clip_b, weight=weight, shake=shake,
                   shake_label=label, modifiers=mods, unit=engine.unit, mode=args.loop or "loop")

    def describe(self) -> dict:
        return {"clip_a": self.clip_a.name, "clip_b": self.clip_b.name, "weight": "/".join(map(str, self.weight)),
                "shake": self.shake_label, "loop": self.mode}

    def inputs(self, n: int):
        """A function of the crowd's clock giving the kernel's (time_a, time_b, weight_b, shake) for n."""
        a, b = self.clip_a, self.clip_b
        offset_b = 0.5 * max(b.duration - b.start, 0.0) if b is a else 0.0
        strength = 0.0 if self.shake_label == "none" else self.shake.amplitude * (1.0 - self.shake.fade)
        speed, mode, weight = self.shake.speed, self.mode, self.weight
        idx = np.arange(n)
        ta, tb, w, f = (np.empty(n) for _ in range(4))

        def scalar(now):  # a few characters: Python floats, not numpy calls of a few elements each
            for i in range(n):
                t = now + i * STAGGER
                ta[i] = wrap(t, a, mode)
                tb[i] = wrap(t + offset_b, b, mode)
                w[i] = weight_at(weight, t, i, math)
                f[i] = math.cos(t * speed) * strength
            return ta, tb, w, f

        def batched(now):
            t = now + idx * STAGGER
            return (wrap(t, a, mode), wrap(t + offset_b, b, mode), weight_at(weight, t, idx, np),
                    np.cos(t * speed) * strength)

        return scalar if n <= 16 else batched

    def fill(self, frame):
        """A function of the crowd's clock writing the inputs of a prepared kernel call in place:
        frame.times (n, 2), frame.weights (n, 2) (1 - w, w) and frame.shake (n,)."""
        n = len(frame.shake)
        inputs = self.inputs(n)
        times, weights, shake = frame.times, frame.weights, frame.shake
        if n > 16 and self.mode == "loop" and self.weight == ("oscillate",):
            return self._fill_looping(frame)
        if n > 16:
            def batched(now):
                ta, tb, w, f = inputs(now)
                times[:, 0], times[:, 1], weights[:, 1], shake[:] = ta, tb, w, f
                np.subtract(1.0, weights[:, 1], out=weights[:, 0])
            return batched
        a, b, mode, weight = self.clip_a, self.clip_b, self.mode, self.weight
        offset_b = 0.5 * max(b.duration - b.start, 0.0) if b is a else 0.0
        strength = 0.0 if self.shake_label == "none" else self.shake.amplitude * (1.0 - self.shake.fade)
        speed = self.shake.speed
        # memoryviews of the arrays: a store costs a third of a numpy one (a frame of one character
        # is a few microseconds, and this is part of it)
        tv, wv, sv = memoryview(times.reshape(-1)), memoryview(weights.reshape(-1)), memoryview(shake)
        if mode == "loop" and weight == ("oscillate",):  # the default task, written out
            sa, la = a.start, max(a.duration - a.start, 1e-9)
            sb, lb = b.start, max(b.duration - b.start, 1e-9)
            sin, cos = math.sin, math.cos

            def looping(now):
                for i in range(n):
                    t = now + i * STAGGER
                    tv[2 * i], tv[2 * i + 1] = sa + (t - sa) % la, sb + (t + offset_b - sb) % lb
                    w = 0.5 + 0.5 * sin(0.8 * t + i)
                    wv[2 * i], wv[2 * i + 1], sv[i] = 1.0 - w, w, cos(t * speed) * strength
            return looping

        def scalar(now):  # a few characters: Python floats stored one by one, no numpy calls
            for i in range(n):
                t = now + i * STAGGER
                tv[2 * i] = wrap(t, a, mode)
                tv[2 * i + 1] = wrap(t + offset_b, b, mode)
                w = weight_at(weight, t, i, math)
                wv[2 * i], wv[2 * i + 1] = 1.0 - w, w
                sv[i] = math.cos(t * speed) * strength
        return scalar


    def _fill_looping(self, frame):
        """The default task for many characters, in place: each input written once, in contiguous
        work arrays (this runs on the calling thread while the kernel's pool waits: at 2 threads
        it was a tenth of the frame)."""
        a, b = self.clip_a, self.clip_b
        n = len(frame.shake)
        offset_b = 0.5 * max(b.duration - b.start, 0.0) if b is a else 0.0
        strength = 0.0 if self.shake_label == "none" else self.shake.amplitude * (1.0 - self.shake.fade)
        sa, la = a.start, max(a.duration - a.start, 1e-9)
        sb, lb = b.start, max(b.duration - b.start, 1e-9)
        base, idx = np.arange(n) * STAGGER, np.arange(n, dtype=np.float64)
        t, u = np.empty(n), np.empty(n)
        times, weights, shake, speed = frame.times, frame.weights, frame.shake, self.shake.speed

        def looping(now):
            np.add(base, now, out=t)
            np.subtract(t, sa, out=u)
            np.mod(u, la, out=u)
            np.add(u, sa, out=times[:, 0])
            np.add(t, offset_b, out=u)
            np.subtract(u, sb, out=u)
            np.mod(u, lb, out=u)
            np.add(u, sb, out=times[:, 1])
            np.multiply(t, 0.8, out=u)  # w = 0.5 + 0.5 sin(0.8 t + i), as weight_at
            np.add(u, idx, out=u)
            np.sin(u, out=u)
            np.multiply(u, 0.5, out=u)
            np.add(u, 0.5, out=weights[:, 1])
            np.subtract(1.0, weights[:, 1], out=weights[:, 0])
            np.multiply(t, speed, out=u)
            np.cos(u, out=u)
            np.multiply(u, strength, out=shake)
        return looping


def wrap(t, clip, mode: str):
    """Playback time -> clip time for a loop mode; t a float or an array."""
    start, length = clip.start, max(clip.duration - clip.start, 1e-9)
    xp = np if isinstance(t, np.ndarray) else math
    if mode == "once":
        return min(max(t, start), clip.duration) if xp is math else np.clip(t, start, clip.duration)
    if mode == "pingpong":
        p = (t - start) % (2 * length)
        return start + length - abs(p - length)
    return start + (t - start) % length


def weight_at(weight: tuple, t, i, xp):
    """Clip B's weight at instance clock t (xp: math for floats, numpy for arrays)."""
    if weight[0] == "fixed":
        return weight[1] if xp is math else np.full(np.shape(t), weight[1])
    if weight[0] == "crossfade":
        at, duration = weight[1], weight[2]
        u = (t - at) / duration if duration > 0 else (t >= at) * 1.0
        return min(max(u, 0.0), 1.0) if xp is math else np.clip(u, 0.0, 1.0)
    return 0.5 + 0.5 * xp.sin(0.8 * t + i)


@contextmanager
def kernel_set_up():
    """A crowd pipeline being made: a bad thread count or a missing numba as one usage line."""
    try:
        yield
    except ValueError as e:
        raise UsageError(f"--threads: {e}") from None
    except ImportError as e:
        raise UsageError(f"--backend numba: numba is not importable ({e})") from None


def time_frames(frame, warmup: int, frames: int) -> np.ndarray:
    """Seconds each of ``frames`` calls of ``frame(k)`` took, after at least 3 untimed ones (they
    compile or load the kernel and warm the caches)."""
    import time

    for k in range(max(warmup, 3)):
        frame(k)
    times = np.empty(frames)
    for k in range(frames):
        start = time.perf_counter()
        frame(k)
        times[k] = time.perf_counter() - start
    return times
