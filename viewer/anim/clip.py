"""Animation clips as packed, read-only key arrays.

All channels that share a path (translation / rotation / scale) and an
interpolation are packed into one ``Track``: their key times and values are
concatenated with per-channel offsets, so sampling every channel of a clip at
N times is a handful of numpy calls, never a loop over joints.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

PATHS = ("translation", "rotation", "scale")
INTERPOLATIONS = ("STEP", "LINEAR", "CUBICSPLINE")
# Key times closer than this (relative, at least 1 us) are one key: above float32's rounding
# (6e-8), far below any frame step (1/240 s).
SAME_KEY = 1e-6


def _ro(a, dtype=None) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Channel:
    """One animated property of one joint, as read from a file.

    ``values`` is (K, D) for STEP / LINEAR and (K, 3, D) for CUBICSPLINE
    (in-tangent, value, out-tangent per key, as glTF stores them).
    """

    target: int
    path: str
    interpolation: str
    times: np.ndarray
    values: np.ndarray


@dataclass(frozen=True)
class Track:
    """All channels of one path ("translation", "rotation", "scale" or "weights") and one
    interpolation in a clip, packed: channel c targets joint ``targets[c]`` and owns keys
    ``offsets[c]:offsets[c + 1]`` of ``times`` / ``values``. ``search`` shifts each channel's times
    into a range of its own, so one ``searchsorted`` finds every channel's key at once."""

    path: str
    interpolation: str
    targets: np.ndarray  # (C,) int32 joint indices
    offsets: np.ndarray  # (C+1,) int64 into times / values
    times: np.ndarray  # (M,) float64, strictly increasing within a channel
    values: np.ndarray  # (M, D) or (M, 3, D) for CUBICSPLINE
    # Derived for sampling: keys shifted so that one searchsorted serves all channels.
    search: np.ndarray = field(init=False, repr=False)
    channel_base: np.ndarray = field(init=False, repr=False)
    first: np.ndarray = field(init=False, repr=False)
    last: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        counts = np.diff(self.offsets)
        channel = np.repeat(np.arange(len(self.targets)), counts)
        tmin = float(self.times.min()) if len(self.times) else 0.0
        tmax = float(self.times.max()) if len(self.times) else 0.0
        stride = (tmax - tmin) + 1.0
        base = np.arange(len(self.targets)) * stride - tmin
        set_ = object.__setattr__
        set_(self, "channel_base", _ro(base, np.float64))
        set_(self, "search", _ro(self.times + base[channel], np.float64))
        set_(self, "first", _ro(self.times[self.offsets[:-1]], np.float64))
        set_(self, "last", _ro(self.times[self.offsets[1:] - 1], np.float64))

    @property
    def starts(self) -> np.ndarray:
        return self.offsets[:-1]

    @property
    def ends(self) -> np.ndarray:
        return self.offsets[1:]


@dataclass(frozen=True)
class MorphChannel:
    """A morph-target ``weights`` channel of one node: W weights per key (its mesh's target count)."""

    target: int
    interpolation: str
    times: np.ndarray
    values: np.ndarray  # (K, W) or (K, 3, W)


@dataclass(frozen=True)
class Clip:
    """One animation as read from a file: keyed joint properties grouped into ``tracks`` (one per
    path and interpolation), morph weights as ``morph_channels`` (packed again as ``morph_tracks``),
    over [``start``, ``duration``] in the clip's own seconds. Read-only; anim/sampling.py samples it
    and the mixer (anim/mixer.py) says at which clip time each playback time reads it."""

    name: str
    duration: float  # the largest key time: playback runs over [0, duration]
    tracks: tuple[Track, ...]
    morph_channels: tuple[MorphChannel, ...] = ()
    start: float = 0.0  # the smallest key time
    # The morph channels packed as tracks of path "weights", one per (interpolation, W).
    morph_tracks: tuple[Track, ...] = ()
    # Rotation keys the file stored off unit length (by more than 1e-3), renormalised here.
    off_unit_rotations: int = 0
    # The file's own key times where the reader added keys between them (FBX: keys that make the
    # interpolation follow the curves); None: every key is the file's.
    authored_times: np.ndarray | None = None

    @property
    def channel_count(self) -> int:
        return sum(len(t.targets) for t in self.tracks) + len(self.morph_channels)

    @property
    def interpolations(self) -> tuple[str, ...]:
        found = {t.interpolation for t in self.tracks} | {m.interpolation for m in self.morph_channels}
        return tuple(i for i in INTERPOLATIONS if i in found)

    @property
    def key_times(self) -> np.ndarray:
        """Every distinct key time of the clip, sorted (for timeline ticks and stepping): the file's."""
        if self.authored_times is not None:
            return distinct_times(self.authored_times)
        parts = [t.times for t in self.tracks] + [m.times for m in self.morph_channels]
        return distinct_times(np.concatenate(parts)) if parts else np.zeros(0)


def distinct_times(times: np.ndarray) -> np.ndarray:
    """Sorted key times, those within ``SAME_KEY`` of the one before dropped: an FBX take's curves
    key the same frames at times a float32 rounding apart, which counted each frame twice."""
    t = np.unique(np.asarray(times, np.float64))
    if len(t) < 2:
        return t
    return t[np.concatenate([[True], np.diff(t) > SAME_KEY * np.maximum(1.0, np.abs(t[1:]))])]


def build_clip(name: str, channels: Iterable[Channel], morph: Iterable[MorphChannel] = ()) -> Clip:
    """Pack channels into tracks grouped by (path, interpolation)."""
    channels = list(channels)
    morph = tuple(morph)
    tracks = []
    off_unit = 0
    for path in PATHS:
        for interp in INTERPOLATIONS:
            group = [c for c in channels if c.path == path and c.interpolation == interp]
            if not group:
                continue
            counts = [len(c.times) for c in group]
            offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
            times = np.concatenate([np.asarray(c.times, np.float64) for c in group])
            values = np.concatenate([np.asarray(c.values, np.float64) for c in group])
            if path == "rotation" and interp != "CUBICSPLINE":
                # Some files store keys slightly off unit length.
                norms = np.linalg.norm(values, axis=-1, keepdims=True)
                off_unit += int(np.sum(np.abs(norms - 1.0) > 1e-3))
                values = values / norms
            tracks.append(
                Track(
                    path=path,
                    interpolation=interp,
                    targets=_ro([c.target for c in group], np.int32),
                    offsets=_ro(offsets),
                    times=_ro(times),
                    values=_ro(values),
                )
            )
    morph_tracks = []
    for interp in INTERPOLATIONS:
        for width in sorted({m.values.shape[-1] for m in morph if m.interpolation == interp}):
            group = [m for m in morph if m.interpolation == interp and m.values.shape[-1] == width]
            offsets = np.concatenate([[0], np.cumsum([len(m.times) for m in group])]).astype(np.int64)
            morph_tracks.append(Track(
                path="weights", interpolation=interp, targets=_ro([m.target for m in group], np.int32),
                offsets=_ro(offsets), times=_ro(np.concatenate([np.asarray(m.times, np.float64) for m in group])),
                values=_ro(np.concatenate([np.asarray(m.values, np.float64) for m in group]))))
    all_times = [c.times for c in channels] + [m.times for m in morph]
    duration = max((float(np.max(t)) for t in all_times if len(t)), default=0.0)
    start = min((float(np.min(t)) for t in all_times if len(t)), default=0.0)
    return Clip(name=name, duration=duration, tracks=tuple(tracks), morph_channels=morph, start=start,
                morph_tracks=tuple(morph_tracks), off_unit_rotations=off_unit)
