"""Keeping the clips of a blend in step: no sync, normalized phase, or foot-contact markers.

A ``SyncGroup`` holds the clips of one blend (a blend space's samples) and one position ``s``
that they share; ``advance`` moves it by a time step under the current weights and ``times``
gives each clip's time.

- ``none``: each clip on its own clock (``s`` is seconds; clip i at s x rate_i).
- ``phase``: normalized time, as ozz's blend sample and PlayCanvas do: every clip at the same
  fraction of its cycle, the cycle lasting the weight-averaged duration sum(w_i len_i / rate_i).
- ``markers``: each clip's cycle cut into segments by its markers (each foot's lowest point while
  down: ``foot_markers``, or given), the same labels in the same cyclic order in every clip. ``s`` counts segments
  (segment k, fraction f). The leader (the highest weight, Unreal's rule) plays at its own pace
  scaled to the weight-averaged cycle; every follower sits at the same fraction f of the same
  segment k of its own. Because every clip reads the one shared ``s``, a change of leader changes
  only the pace, never a clip's time: no pop. A clip whose markers do not follow the pattern (an
  idle with both feet down) is placed by phase within the group's segments.

``phase`` is ``markers`` with one marker at each clip's start, so one code path does both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SYNCS = ("none", "phase", "markers")
# A foot is down within 3% of the leg's length of its lowest: anim/ik.py's 6% (for locking) also
# takes in the dip of a swinging foot on Xbot's walk (5.5%), which would be a second step.
MARKER_HEIGHT = 0.03
MARKER_BOTTOM = 0.01  # the bottom of a contact: within 1% of the leg's length of its lowest


@dataclass(frozen=True)
class Track:
    """One clip of a sync group: its span, its rate scale and its markers (clip time, label)."""

    start: float
    length: float
    rate: float = 1.0
    markers: tuple[tuple[float, str], ...] = ()


class MarkerMap:
    """The piecewise-linear map between the group's position s (segments) and one clip's time."""

    def __init__(self, track: Track, knots: np.ndarray):
        self.track = track
        self.knots = knots  # (M + 1,) unwrapped clip times of the markers; the last = first + length
        self.count = len(knots) - 1

    def unwrapped(self, s: float) -> float:
        cycle, pos = divmod(s, self.count)
        k = min(int(pos), self.count - 1)
        f = pos - k
        return self.knots[k] + f * (self.knots[k + 1] - self.knots[k]) + cycle * self.track.length

    def time(self, s: float) -> float:
        """The clip time (in [start, start + length)) at group position s."""
        tr = self.track
        if tr.length <= 0:
            return tr.start
        return tr.start + (self.unwrapped(s) - tr.start) % tr.length

    def position(self, u: float) -> float:
        """The group position s (unbounded) at unwrapped clip time u: the inverse of ``unwrapped``."""
        length = self.track.length
        if length <= 0:
            return 0.0
        cycle, rel = divmod(u - self.knots[0], length)
        v = self.knots[0] + rel
        k = int(np.clip(np.searchsorted(self.knots, v, side="right") - 1, 0, self.count - 1))
        seg = self.knots[k + 1] - self.knots[k]
        f = (v - self.knots[k]) / seg if seg > 0 else 0.0
        return cycle * self.count + k + min(max(f, 0.0), 1.0)


def _aligned_knots(track: Track, pattern: list[str]) -> np.ndarray | None:
    """The track's marker times rotated to start at ``pattern``'s first label, or None if its
    cyclic sequence of labels is not the pattern."""
    ms = sorted(track.markers)
    labels = [m[1] for m in ms]
    if len(labels) != len(pattern):
        return None
    for r in range(len(ms)):
        if labels[r:] + labels[:r] == pattern:
            times = [m[0] for m in ms[r:]] + [m[0] + track.length for m in ms[:r]]
            return np.array(times + [times[0] + track.length])
    return None


def _uniform(track: Track, count: int) -> np.ndarray:
    return track.start + track.length * np.arange(count + 1) / count


class SyncGroup:
    """The clips of one blend sharing one position; see the module's docstring for each mode."""

    def __init__(self, tracks: list[Track], mode: str = "phase"):
        if mode not in SYNCS:
            raise ValueError(f"sync {mode!r}: expected one of {', '.join(SYNCS)}")
        self.tracks = list(tracks)
        self.mode = mode
        self.s: float | None = None  # set by the first call: the leader at its clip's start
        self.s0 = 0.0
        self.free: list[int] = []  # markers mode: the tracks placed by phase (no matching markers)
        self.labels: list[str] = []  # markers mode: the label of each segment's first marker
        pattern = next((sorted(t.markers) for t in tracks if t.markers), None) if mode == "markers" else None
        if pattern is None:
            self.maps = [MarkerMap(t, _uniform(t, 1)) for t in tracks]
            if mode == "markers":
                self.free = list(range(len(tracks)))
            return
        labels = [m[1] for m in pattern]
        self.labels = labels
        self.maps = []
        for i, t in enumerate(tracks):
            knots = _aligned_knots(t, labels)
            if knots is None:
                self.free.append(i)
                knots = _uniform(t, len(labels))
            self.maps.append(MarkerMap(t, knots))

    def cycle_length(self, weights: np.ndarray) -> float:
        """The weight-averaged duration sum(w_i len_i / rate_i) / sum(w_i) of one cycle."""
        w = np.asarray(weights, float)
        lengths = np.array([t.length / t.rate if t.rate else math.inf for t in self.tracks])
        total = w.sum()
        return float((w * lengths).sum() / total) if total > 0 else float(lengths.max())

    def leader(self, weights: np.ndarray) -> int:
        """The highest weight (the first declared on a tie)."""
        return int(np.argmax(np.asarray(weights, float)))

    def _start(self, weights: np.ndarray) -> None:
        if self.s is None:
            m = self.maps[self.leader(weights)]
            self.s = self.s0 = 0.0 if self.mode == "none" else m.position(m.track.start)

    def advance(self, weights: np.ndarray, dt: float) -> None:
        """Move the shared position by dt seconds under ``weights``."""
        self._start(weights)
        if self.mode == "none":
            self.s += dt
            return
        i = self.leader(weights)
        m = self.maps[i]
        cycle = self.cycle_length(weights)
        if not (m.track.length > 0 and math.isfinite(cycle) and cycle > 0):
            return
        u = m.unwrapped(self.s) + dt * m.track.length / cycle
        self.s = m.position(u)

    def times(self, weights: np.ndarray) -> list[float]:
        """Each clip's time at the current position."""
        self._start(weights)
        if self.mode == "none":
            return [t.start + (self.s * t.rate) % t.length if t.length > 0 else t.start for t in self.tracks]
        return [m.time(self.s) for m in self.maps]

    def phase(self, weights: np.ndarray) -> float:
        """Where in its cycle (0..1) the group is (the leader's under ``none``)."""
        return self.cycles(weights) % 1.0

    def cycles(self, weights: np.ndarray) -> float:
        """Cycles since the start, with the fraction (what an "at end" switch waits on)."""
        self._start(weights)
        if self.mode == "none":
            t = self.tracks[self.leader(weights)]
            return self.s * t.rate / t.length if t.length > 0 else 0.0
        return (self.s - self.s0) / self.maps[0].count

    def markers_near(self, weights: np.ndarray, before: float, after: float) -> list[tuple[float, str]]:
        """The markers within ``before`` seconds back and ``after`` ahead, as (seconds from now, label),
        the weights held (what the timeline draws): the leader reaches its marker k when the shared
        position crosses k, at its pace of len / cycle clip seconds per second."""
        if self.mode != "markers" or not self.labels:
            return []
        self._start(weights)
        m = self.maps[self.leader(weights)]
        cycle = self.cycle_length(weights)
        if not (m.track.length > 0 and math.isfinite(cycle) and cycle > 0):
            return []
        pace = m.track.length / cycle
        now = m.unwrapped(self.s)
        out = []
        k = math.floor(self.s - before * pace * m.count / m.track.length) - 1
        while True:
            dt = (m.unwrapped(k) - now) / pace
            if dt > after:
                return out
            if dt >= -before:
                out.append((dt, self.labels[k % m.count]))
            k += 1

    def set_phase(self, phase: float, weights: np.ndarray) -> None:
        """Place the group at ``phase`` (0..1) of its cycle: a synced switch starts here."""
        self._start(weights)
        phase = phase % 1.0
        if self.mode == "none":
            t = self.tracks[self.leader(weights)]
            self.s = phase * t.length / t.rate if t.rate else 0.0
        else:
            self.s = self.s0 + phase * self.maps[0].count


def foot_markers(ankle: np.ndarray, times: np.ndarray, leg_length: float, label: str,
                 height: float = MARKER_HEIGHT, bottom: float = MARKER_BOTTOM) -> list[tuple[float, str]]:
    """A marker at each contact of one foot over a looping clip, the ankle (F, 3) sampled evenly at
    ``times`` over one cycle (its end excluded). A contact is a run of frames within ``height`` x leg
    length of the ankle's lowest (height alone, not anim/ik.py's low-and-slow test: on a walk in place
    the planted foot slides back at walking speed and is never slow); its marker is the middle of the
    frames within ``bottom`` x leg length of the run's lowest: the lowest point, robustly (Xbot's walk
    keeps a foot within 3 mm of its lowest over 15% of the cycle, where the bare minimum wanders).
    A foot that never lifts (an idle) has no markers."""
    y = ankle[:, 1]
    contact = y <= y.min() + height * leg_length
    if contact.all() or not contact.any() or len(times) < 2:
        return []
    f = len(times)
    step = float(times[1] - times[0])
    first = int(np.flatnonzero(~contact)[0])  # walk the cycle from a lifted frame: runs never wrap
    unwrapped = np.where(np.arange(f) >= first, times, times + f * step)
    out, run = [], []
    for idx in [*((np.arange(f) + first) % f), first]:
        if contact[idx]:
            run.append(idx)
        elif run:
            low = [k for k in run if y[k] <= y[run].min() + bottom * leg_length]
            mid = float(np.mean(unwrapped[low]))
            out.append((float(times[0] + (mid - times[0]) % (f * step)), label))
            run = []
    return sorted(out)
