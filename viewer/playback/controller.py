"""Playback of one clip: play / pause, speed (negative runs backwards), loop / once /
ping-pong, scrubbing and stepping key to key. Pure state, no clock: the caller
passes dt, so a fixed-dt run is deterministic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MODES = ("loop", "once", "pingpong")


def wrap_time(t: float, start: float, end: float, mode: str) -> float:
    """Clip time for an unbounded playback time t, by loop mode."""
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
        if self.playing:
            self.time += dt * self.speed
            if self.mode == "once":  # clamp so that reversing starts from the end at once
                self.time = min(max(self.time, self.start), self.end)
        return self.clip_time()

    def scrub(self, t: float):
        self.time = float(t)

    def step_key(self, key_times: np.ndarray, direction: int = 1) -> float:
        """Pause and jump to the next (direction > 0) or previous key time of the clip."""
        self.playing = False
        now = self.clip_time()
        keys = np.asarray(key_times)
        if len(keys) == 0:
            return now
        if direction > 0:
            later = keys[keys > now + 1e-9]
            self.time = float(later[0]) if len(later) else float(keys[0])
        else:
            earlier = keys[keys < now - 1e-9]
            self.time = float(earlier[-1]) if len(earlier) else float(keys[-1])
        return self.clip_time()
