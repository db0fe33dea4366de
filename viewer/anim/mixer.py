"""Actions in a mixer, in the manner of three.js's AnimationMixer / AnimationAction.

An action is a clip with its own time mapping (the playback time at which the
clip's time 0 plays, a speed, a loop mode, optionally phase-locked to another
action), a weight with linear fade-in / fade-out ramps, a per-joint mask and a
blend kind: ``mix`` actions form the base pose (a normalised weighted sum, the
rest pose filling what their weights leave), then ``override`` and ``add``
actions are layered on top in order. Cross-fades, "B after A" transitions and
blends are all just schedules of such actions.

Everything is closed-form in the playback time t (no state is carried from one
frame to the next), so the pose at t is the same however t was reached.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .blending import add, mix, override
from .clip import Clip
from .sampling import LocalPose, sample
from .skeleton import Skeleton

MODES = ("loop", "once", "pingpong")
BLENDS = ("mix", "override", "add")

Fade = tuple[float, float]  # (playback time it starts, duration in seconds)


def wrap_time(t: float, start: float, end: float, mode: str) -> float:
    """Clip time for an unbounded time t on a clip spanning [start, end], by loop mode."""
    length = end - start
    if length <= 0:
        return start
    if mode == "loop":
        return start + float(np.mod(t - start, length))
    if mode == "once":
        return float(min(max(t, start), end))
    if mode == "pingpong":
        u = float(np.mod(t - start, 2 * length))
        return start + (u if u <= length else 2 * length - u)
    raise ValueError(f"loop mode {mode!r}: expected one of {', '.join(MODES)}")


def ramp(t: float, fade: Fade | None) -> float:
    """0 before the fade, 1 after it, linear in between (a zero duration is a step at its start)."""
    if fade is None:
        return 1.0
    at, duration = fade
    if t < at:
        return 0.0
    if duration <= 0 or t >= at + duration:
        return 1.0
    return (t - at) / duration


def weight_at(weight: float, fade_in: Fade | None, fade_out: Fade | None, t: float) -> float:
    """An action's effective weight at playback time t: its weight times the fade ramps."""
    w = weight
    if fade_in is not None:
        w *= ramp(t, fade_in)
    if fade_out is not None:
        w *= 1.0 - ramp(t, fade_out)
    return w


@dataclass(frozen=True)
class ClipAction:
    """A clip as the mixer plays it: the Clip itself with its weight, time mapping, fades, mask and
    blend (playback.state.Action is the same by name, as plain data; schedule.resolve makes this)."""

    clip: Clip
    weight: float = 1.0
    start: float = 0.0  # the playback time at which the clip's time 0 plays
    speed: float = 1.0
    loop: str = "loop"
    fade_in: Fade | None = None
    fade_out: Fade | None = None
    mask: np.ndarray | None = None  # (J,) per-joint factors of the weight; None: every joint
    blend: str = "mix"  # mix | override | add (the clip minus its first frame)
    sync: ClipAction | None = None  # phase-locked to this action until the fade-in ends (warp)

    def weight_at(self, t: float) -> float:
        return weight_at(self.weight, self.fade_in, self.fade_out, t)

    @property
    def length(self) -> float:
        return self.clip.duration - self.clip.start

    def phase(self, t: float) -> float:
        """Where in its cycle (0..1) the clip is at playback time t."""
        if self.length <= 0:
            return 0.0
        return (wrap_time(self.unwrapped_time(t), self.clip.start, self.clip.duration, "loop")
                - self.clip.start) / self.length

    def unwrapped_time(self, t: float) -> float:
        if self.sync is not None and self.fade_in is not None and self.length > 0:
            # the warp: at the leader's phase during the fade-in, then on at its own rate
            until = self.fade_in[0] + max(self.fade_in[1], 0.0)
            u = self.clip.start + self.sync.phase(min(t, until)) * self.length
            return u + max(t - until, 0.0) * self.speed
        return (t - self.start) * self.speed

    def time_at(self, t: float) -> float:
        """The clip time this action samples at playback time t."""
        return wrap_time(self.unwrapped_time(t), self.clip.start, self.clip.duration, self.loop)

    def span(self) -> tuple[float, float]:
        """The playback times over which the clip plays through once."""
        if self.speed == 0:
            return (-np.inf, np.inf)
        a = self.start + self.clip.start / self.speed
        b = self.start + self.clip.duration / self.speed
        return (min(a, b), max(a, b))


@dataclass(frozen=True)
class Weighted:
    """One base action as sampled at a playback time."""

    action: ClipAction
    time: float
    weight: float

    @property
    def clip(self) -> Clip:
        return self.action.clip


class Mixer:
    """A list of actions played together: at each playback time, the ``mix`` actions audible then
    (``base``) blended into the base pose, the ``override`` / ``add`` ones (``layers``) on top in
    order. It holds no time and no state between calls: every method is a function of t.
    Engine.resolve builds one per evaluation from AnimState.actions (SourcedMixer for a graph)."""

    def __init__(self, actions: list[ClipAction]):
        for a in actions:
            if a.blend not in BLENDS:
                raise ValueError(f"blend {a.blend!r}: expected one of {', '.join(BLENDS)}")
        self.actions = list(actions)

    def base(self, t: float) -> list[Weighted]:
        """The mix actions audible at t, with their clip times and weights."""
        out = []
        for a in self.actions:
            if a.blend == "mix":
                w = a.weight_at(t)
                if w > 0:
                    out.append(Weighted(a, a.time_at(t), w))
        return out

    def layers(self, t: float) -> list[Weighted]:
        """The override / add actions audible at t, in order."""
        return [Weighted(a, a.time_at(t), a.weight_at(t)) for a in self.actions
                if a.blend != "mix" and a.weight_at(t) > 0]

    def current(self, t: float) -> ClipAction | None:
        """The base action that weighs most at t (the later one on a tie): what is playing."""
        best = None
        for x in self.base(t):
            if best is None or x.weight >= best.weight:
                best = x
        return best.action if best is not None else None

    def span(self) -> tuple[float, float]:
        """Playback times over which the base actions play through once (all time with none)."""
        spans = [a.span() for a in self.actions if a.blend == "mix"]
        if not spans:
            return (-np.inf, np.inf)
        return (min(s[0] for s in spans), max(s[1] for s in spans))

    def local_pose(self, skeleton: Skeleton, t: float, interp: str = "auto") -> LocalPose:
        """(1, J, .) local TRS at playback time t."""
        return self.apply_layers(self.mix_base(skeleton, self.base(t), interp), skeleton, self.layers(t), interp)

    @staticmethod
    def mix_base(skeleton: Skeleton, base: list[Weighted], interp: str = "auto") -> LocalPose:
        """(1, J, .) the base actions as ``base`` gave them, mixed (the rest pose where there are none)."""
        if base:
            return mix([sample(x.clip, skeleton, [x.time], interp) for x in base], [x.weight for x in base],
                       skeleton)
        return sample(None, skeleton, [0.0])

    @staticmethod
    def apply_layers(pose: LocalPose, skeleton: Skeleton, layers: list[Weighted], interp: str = "auto") -> LocalPose:
        """``pose`` with the override / add actions as ``layers`` gave them on top, in order."""
        for x in layers:
            a = x.action
            weight = x.weight if a.mask is None else a.mask * x.weight
            layer = sample(a.clip, skeleton, [x.time], interp)
            if a.blend == "add":
                pose = add(pose, layer, sample(a.clip, skeleton, [a.clip.start], interp), weight, skeleton)
            else:
                pose = override(pose, layer, weight, skeleton)
        return pose


class SourcedMixer(Mixer):
    """A mixer whose base pose comes from a source, t -> [(clip, clip time, weight)] (an animation
    graph's blend spaces and states), with the override / add ``actions`` on top as usual."""

    def __init__(self, actions: list[ClipAction], source, span):
        super().__init__([a for a in actions if a.blend != "mix"])
        self.source = source
        self._span = span  # () -> (start, end): asked only when the clock or an export needs it

    def base(self, t: float) -> list[Weighted]:
        # each clip as an action whose time at t is the source's (held, never wrapped again)
        return [Weighted(ClipAction(clip, weight=w, start=t - time, loop="once"), time, w)
                for clip, time, w in self.source(t) if w > 0]

    def span(self) -> tuple[float, float]:
        return self._span()
