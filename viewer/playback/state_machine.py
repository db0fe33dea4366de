"""The graph's motions at run time: a clip, a blend space or a state machine, each stepped by dt.

Every player has the same small surface: ``advance(dt, params)`` moves it on, ``entries(params)``
says what it plays now as (clip, clip time, weight), ``phase`` / ``cycles`` / ``to_end`` say where it
is in its cycle (what a synced or "at end" switch reads), ``set_phase`` places it, ``clone`` copies
its run (the deterministic run keeps snapshots). Nothing reads a clock: the same steps give the
same run, so playback/graph_run.py can evaluate any t by stepping from 0.

The machine's rules, as Godot's AnimationNodeStateMachine (its tests are the model of ours):
each step, of the transitions out of the current state (or from "*") whose conditions hold, the
ready ones compete: immediate and synced ones at once, "at end" ones only if the state's cycle ends
within the step (they then switch at that exact moment, the rest of the step in the new state).
The lowest priority number wins, then the one declared last; declaration order never decides
otherwise. An immediate switch starts the new state at its start, a synced one at the old state's
phase; the old state plays on, fading out linearly over the transition's duration. A switch during
a fade fades out everything audible, each from the weight it had.
"""

from __future__ import annotations

import math

import numpy as np

from ..anim.blend_space import Axis, Smoother
from ..anim.clip import Clip
from ..anim.sync import SyncGroup, Track
from .graph import BlendSpec, ClipSpec, MachineSpec, TransitionSpec, blend_space

EPS = 1e-9
Entry = tuple[Clip, float, float]  # (clip, clip time, weight)


def _length(clip: Clip) -> float:
    return clip.duration - clip.start


def _to_end(cycles: float, cycle_seconds: float) -> float:
    """Seconds until the cycle in progress ends (a cycle just ended: the next one)."""
    if not (math.isfinite(cycle_seconds) and cycle_seconds > 0):
        return math.inf
    return (math.floor(cycles + EPS) + 1.0 - cycles) * cycle_seconds


class ClipPlayer:
    def __init__(self, spec: ClipSpec, clip: Clip):
        self.spec, self.clip = spec, clip
        self.u = 0.0  # clip seconds played since the state was entered

    def clone(self) -> ClipPlayer:
        c = ClipPlayer(self.spec, self.clip)
        c.u = self.u
        return c

    def advance(self, dt: float, _params: dict) -> None:
        self.u += dt * self.spec.rate

    def time(self) -> float:
        length = _length(self.clip)
        if length <= 0:
            return self.clip.start
        if self.spec.loop:
            return self.clip.start + self.u % length
        return self.clip.start + min(max(self.u, 0.0), length)

    def entries(self, _params: dict) -> list[Entry]:
        return [(self.clip, self.time(), 1.0)]

    def cycles(self, _params: dict) -> float:
        length = _length(self.clip)
        return self.u / length if length > 0 else 0.0

    def phase(self, params: dict) -> float:
        c = self.cycles(params)
        return c % 1.0 if self.spec.loop else min(c, 1.0)

    def to_end(self, params: dict) -> float:
        length, rate = _length(self.clip), self.spec.rate
        if not self.spec.loop:
            return max(length - self.u, 0.0) / rate if rate > 0 else math.inf
        return _to_end(self.cycles(params), length / rate if rate > 0 else math.inf)

    def set_phase(self, phase: float, _params: dict) -> None:
        self.u = phase * _length(self.clip)


class BlendPlayer:
    """A blend space: its samples' weights from the (smoothed) parameters, their times from a SyncGroup."""

    def __init__(self, spec: BlendSpec, clips: list[Clip], markers: list[tuple]):
        self.spec, self.clips = spec, clips
        self.space = blend_space(spec)
        tracks = [Track(c.start, _length(c), s.rate, tuple(m))
                  for c, s, m in zip(clips, spec.samples, markers, strict=True)]
        self.group = SyncGroup(tracks, spec.sync)
        self.smoothers = [Smoother(a) for a in spec.axes]

    def clone(self) -> BlendPlayer:
        c = object.__new__(BlendPlayer)
        c.spec, c.clips, c.space = self.spec, self.clips, self.space
        c.group = object.__new__(SyncGroup)
        c.group.__dict__.update(self.group.__dict__)
        c.smoothers = [Smoother(s.axis, s.value) for s in self.smoothers]
        return c

    def inputs(self, params: dict) -> tuple[float, ...]:
        """The input as the space reads it: the smoothed value on a smoothed axis (once stepped), else
        the parameter itself."""
        return tuple(s.value if s.value is not None and s.axis.smoothing > 0
                     else s.axis.clamp(float(params.get(p, 0.0)))
                     for s, p in zip(self.smoothers, self.spec.parameters, strict=True))

    def weights(self, params: dict) -> np.ndarray:
        return self.space.weights(*self.inputs(params))

    def advance(self, dt: float, params: dict) -> None:
        w = self.weights(params)  # the step runs under the weights at its start
        for s, p in zip(self.smoothers, self.spec.parameters, strict=True):
            s.step(float(params.get(p, 0.0)), dt)
        self.group.advance(w, dt)

    def entries(self, params: dict) -> list[Entry]:
        w = self.weights(params)
        return [(c, t, float(x)) for c, t, x in zip(self.clips, self.group.times(w), w, strict=True) if x > 0]

    def leader(self, params: dict) -> int:
        return self.group.leader(self.weights(params))

    def cycles(self, params: dict) -> float:
        return self.group.cycles(self.weights(params))

    def phase(self, params: dict) -> float:
        return self.group.phase(self.weights(params))

    def to_end(self, params: dict) -> float:
        w = self.weights(params)
        if self.spec.sync == "none":
            t = self.group.tracks[self.group.leader(w)]
            seconds = t.length / t.rate
        else:
            seconds = self.group.cycle_length(w)
        return _to_end(self.group.cycles(w), seconds)

    def set_phase(self, phase: float, params: dict) -> None:
        self.group.set_phase(phase, self.weights(params))


class MachinePlayer:
    """A state machine: the current state's player, the ones fading out, the transition in progress."""

    def __init__(self, spec: MachineSpec, build):
        self.spec, self.build = spec, build  # build(motion spec) -> a fresh player
        self.current = spec.start
        self.player = build(spec.states[spec.start])
        self.outgoing: list[tuple[object, float]] = []  # (player, its weight when the fade began)
        self.transition: TransitionSpec | None = None  # the fade in progress
        self.elapsed = 0.0  # seconds into that fade
        self.previous: str | None = None  # the state it left last (what the fade fades out)

    def clone(self) -> MachinePlayer:
        c = object.__new__(MachinePlayer)
        c.spec, c.build, c.current, c.transition, c.elapsed, c.previous = (
            self.spec, self.build, self.current, self.transition, self.elapsed, self.previous)
        c.player = self.player.clone()
        c.outgoing = [(p.clone(), w) for p, w in self.outgoing]
        return c

    def progress(self) -> float:
        """How far (0..1) the fade in progress is; 1 with none."""
        if self.transition is None or self.transition.duration <= 0:
            return 1.0
        return min(self.elapsed / self.transition.duration, 1.0)

    def choose(self, dt: float, params: dict) -> tuple[TransitionSpec, float] | None:
        """The transition this step takes and how far into the step it switches, or None."""
        best = None
        for tr in self.spec.transitions:
            if tr.src not in (self.current, "*") or (tr.src == "*" and tr.dst == self.current):
                continue
            if not all(c.holds(params) for c in tr.when):
                continue
            delay = 0.0
            if tr.switch == "at_end":
                delay = self.player.to_end(params)
                if delay > dt + EPS:
                    continue
                delay = min(delay, dt)
            key = (tr.priority, -tr.order)
            if best is None or key < best[0]:
                best = (key, tr, delay)
        return None if best is None else (best[1], best[2])

    def advance(self, dt: float, params: dict) -> None:
        chosen = self.choose(dt, params)
        if chosen is None:
            self._tick(dt, params)
            return
        tr, delay = chosen
        if delay > 0:
            self._tick(delay, params)
        self._switch(tr, params)
        self._tick(dt - delay, params)

    def _tick(self, dt: float, params: dict) -> None:
        self.player.advance(dt, params)
        for p, _ in self.outgoing:
            p.advance(dt, params)
        if self.transition is not None:
            self.elapsed += dt
            if self.progress() >= 1.0 - EPS:
                self.transition, self.outgoing, self.elapsed = None, [], 0.0

    def _switch(self, tr: TransitionSpec, params: dict) -> None:
        p = self.progress()
        audible = [(self.player, p)] + [(o, w * (1.0 - p)) for o, w in self.outgoing]
        new = self.build(self.spec.states[tr.dst])
        if tr.switch == "sync":
            new.set_phase(self.player.phase(params), params)
        self.previous, self.current, self.player = self.current, tr.dst, new
        if tr.duration > 0:
            self.transition, self.elapsed = tr, 0.0
            self.outgoing = [(o, w) for o, w in audible if w > 0]
        else:
            self.transition, self.elapsed, self.outgoing = None, 0.0, []

    def entries(self, params: dict) -> list[Entry]:
        p = self.progress()
        out = [(c, t, w * p) for c, t, w in self.player.entries(params)]
        for o, w0 in self.outgoing:
            out += [(c, t, w * w0 * (1.0 - p)) for c, t, w in o.entries(params)]
        return [e for e in out if e[2] > 0]

    def cycles(self, params: dict) -> float:
        return self.player.cycles(params)

    def phase(self, params: dict) -> float:
        return self.player.phase(params)

    def to_end(self, params: dict) -> float:
        return self.player.to_end(params)

    def set_phase(self, phase: float, params: dict) -> None:
        self.player.set_phase(phase, params)


def builder(clip_of, markers_of):
    """The function making a fresh player for a motion spec: clip_of(name) -> Clip,
    markers_of(clip, given) -> the clip's markers (the graph's, or found from the clip)."""

    def build(spec):
        if isinstance(spec, ClipSpec):
            return ClipPlayer(spec, clip_of(spec.clip))
        if isinstance(spec, BlendSpec):
            clips = [clip_of(s.clip) for s in spec.samples]
            markers = [markers_of(c, spec.markers.get(s.clip)) if spec.sync == "markers" else ()
                       for c, s in zip(clips, spec.samples, strict=True)]
            return BlendPlayer(spec, clips, markers)
        if isinstance(spec, MachineSpec):
            return MachinePlayer(spec, build)
        raise TypeError(f"not a motion: {spec!r}")

    return build


__all__ = ["Axis", "BlendPlayer", "ClipPlayer", "MachinePlayer", "builder"]
