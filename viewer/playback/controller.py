"""The one clock: play / pause, speed (negative runs backwards), loop / once / ping-pong,
scrubbing and stepping key to key. No wall clock inside: the caller passes dt, so a
fixed-dt run is deterministic.

``advance_time`` is the only code that moves a playback time. ``Playback`` runs it over
its own fields (one clip, the tests' unit); ``Clock`` runs it over an AnimState and its
engine's schedule, and is what the window, render-anim and the API step.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..anim.mixer import MODES, wrap_time

if TYPE_CHECKING:
    from ..anim.pose import Pose
    from .engine import Engine

__all__ = ["MODES", "Clock", "Playback", "advance_time", "next_key", "wrap_time"]


def advance_time(time: float, dt: float, speed: float, mode: str, start: float, end: float,
                 playing: bool = True) -> float:
    """The playback time after dt seconds. In "once" it stays within [start, end], so that
    reversing after the end starts back from the end at once."""
    if not playing:
        return time
    time += dt * speed
    if mode == "once" and start <= end:
        time = min(max(time, start), end)
    return time


def next_key(key_times: np.ndarray, now: float, direction: int) -> float:
    """The next (direction > 0) or previous key time after clip time ``now``, wrapping round."""
    keys = np.asarray(key_times)
    if len(keys) == 0:
        return now
    if direction > 0:
        later = keys[keys > now + 1e-9]
        return float(later[0]) if len(later) else float(keys[0])
    earlier = keys[keys < now - 1e-9]
    return float(earlier[-1]) if len(earlier) else float(keys[-1])


@dataclass
class Playback:
    start: float = 0.0
    end: float = 1.0
    time: float = 0.0  # the unbounded playback clock; clip_time() wraps it
    speed: float = 1.0
    mode: str = "loop"
    playing: bool = True

    def clip_time(self) -> float:
        return wrap_time(self.time, self.start, self.end, self.mode)

    def advance(self, dt: float) -> float:
        self.time = advance_time(self.time, dt, self.speed, self.mode, self.start, self.end, self.playing)
        return self.clip_time()

    def scrub(self, t: float) -> None:
        self.time = float(t)

    def step_key(self, key_times: np.ndarray, direction: int = 1) -> float:
        """Pause and jump to the next (direction > 0) or previous key time of the clip."""
        self.playing = False
        self.time = next_key(key_times, self.clip_time(), direction)
        return self.clip_time()


class Clock:
    """The playback clock of an engine's AnimState (time, speed, mode, playing live there)."""

    def __init__(self, engine: Engine):
        self.engine = engine

    def advance(self, dt: float) -> float:
        """Move the playback time by dt * speed (held within the schedule in "once"); returns it."""
        st = self.engine.state
        start, end = self.engine.span()
        st.time = advance_time(st.time, dt, st.speed, st.mode, start, end, st.playing)
        return st.time

    def tick(self, dt: float, draw_only: bool = False) -> Pose:
        """One real-time frame: advance, then the pose at the new time, springs stepped by dt."""
        return self.tick_all(dt, [self.engine], draw_only)[0]

    def tick_all(self, dt: float, engines: list[Engine], draw_only: bool = False) -> list[Pose]:
        """``tick`` for several engines on this one clock (the window's compare views): each
        evaluates at the clock's time; springs move by dt of real time while playing."""
        spring_dt = dt if self.engine.state.playing else 0.0
        t = self.advance(dt)
        return [e.evaluate(t, spring_dt, draw_only) for e in engines]

    def seek(self, t: float) -> None:
        """Jump to playback time t; springs restart from rest."""
        self.engine.state.time = float(t)
        self.engine.restart_springs()

    def step_key(self, direction: int) -> None:
        """Pause on the next / previous key of the clip that is playing."""
        e = self.engine
        st = e.state
        st.playing = False
        action = e.mixer().current(st.time)
        if action is None:
            return
        now = action.time_at(st.time)
        target = next_key(action.clip.key_times, now, direction)
        self.seek(st.time + (target - now) / (action.speed or 1.0))
