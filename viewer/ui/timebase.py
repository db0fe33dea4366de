"""Clip time as a user reads it: the clip's frame rate, frame numbers, key times per joint.

Files store key times in seconds, not a rate; the rate is the median key spacing,
snapped to a common rate (24, 25, 30, 60, ...) within 1%. Results are cached per
clip: they are read every frame and the clips never change.
"""

from __future__ import annotations

import weakref

import numpy as np

from ..anim.clip import distinct_times

COMMON_RATES = (8, 10, 12, 15, 20, 24, 25, 30, 48, 50, 60, 90, 100, 120, 240)
DEFAULT_RATE = 30.0  # a clip with a single key, or keys at no regular spacing


def per_clip(fn):
    """Memoise fn(clip, *args) by the clip's identity (clips are frozen, hold arrays, hash by value).
    An entry holds its clip weakly and goes with it: holding the clips, 512 entries kept the clips
    of dozens of closed models alive (tools/soak.py --window: +90 MB over 500 opens)."""
    memo: dict = {}

    def wrapper(clip, *args):
        key = (id(clip), *args)
        hit = memo.get(key)
        if hit is None or hit[0]() is not clip:
            hit = memo[key] = (weakref.ref(clip, lambda _, k=key: memo.pop(k, None)), fn(clip, *args))
        return hit[1]

    wrapper.__doc__ = fn.__doc__
    return wrapper


@per_clip
def _keys(clip) -> np.ndarray:
    return clip.key_times


def key_times(clip) -> np.ndarray:
    return _keys(clip)


@per_clip
def clip_rate(clip) -> float:
    """Frames per second the clip was keyed at."""
    keys = _keys(clip)
    if len(keys) < 2:
        return DEFAULT_RATE
    step = float(np.median(np.diff(keys)))
    if step <= 1e-6:
        return DEFAULT_RATE
    rate = 1.0 / step
    for common in COMMON_RATES:
        if abs(rate - common) <= 0.01 * common:
            return float(common)
    return round(rate, 2)


def frame_at(clip, t: float) -> float:
    """The (fractional) frame number at clip time t, frame 0 at the clip's start."""
    return (t - clip.start) * clip_rate(clip)


def frame_count(clip) -> int:
    """Frames from the clip's first to its last key, both counted."""
    return int(round(frame_at(clip, clip.duration))) + 1


@per_clip
def joint_key_times(clip, joint: int) -> np.ndarray:
    """Every distinct key time of the channels that animate ``joint``."""
    parts = []
    for track in clip.tracks:
        for c in np.flatnonzero(track.targets == joint):
            parts.append(track.times[track.offsets[c]:track.offsets[c + 1]])
    return distinct_times(np.concatenate(parts)) if parts else np.zeros(0)


def clip_summary(clip) -> str:
    """"1.10 s, 34 frames at 30 fps, 34 keys" for the clip list."""
    return (f"{clip.duration - clip.start:.2f} s, {frame_count(clip)} frames at {clip_rate(clip):g} fps, "
            f"{len(_keys(clip))} keys")
