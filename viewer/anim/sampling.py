"""Sampling clips into local TRS poses, for a batch of times at once.

``mode`` chooses the key interpolation at playback:
  auto     what the file says (glTF STEP / LINEAR / CUBICSPLINE);
  nearest  the key closest in time (a tie takes the earlier key);
  linear   lerp for translation and scale, shortest-path slerp for rotation;
  cubic    the file's CUBICSPLINE where it has tangents, otherwise a C1
           Hermite through the keys with finite-difference (Catmull-Rom style)
           tangents scaled for uneven key spacing; rotations normalised.
Before the first key a channel holds its first value, after the last its last.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import quat
from .clip import Clip, Track
from .skeleton import Skeleton

MODES = ("auto", "nearest", "linear", "cubic")


@dataclass
class LocalPose:
    """Local joint transforms with a leading batch axis: t (N,J,3), r (N,J,4 xyzw), s (N,J,3), and
    the nodes' morph weights (N, S) in ``skeleton.morph``'s slots (None: the rest weights)."""

    translation: np.ndarray
    rotation: np.ndarray
    scale: np.ndarray
    weights: np.ndarray | None = None

    @classmethod
    def rest(cls, skeleton: Skeleton, batch: int = 1) -> LocalPose:
        return cls(
            np.repeat(skeleton.rest_translation[None], batch, axis=0),
            np.repeat(skeleton.rest_rotation[None], batch, axis=0),
            np.repeat(skeleton.rest_scale[None], batch, axis=0),
            np.repeat(skeleton.morph.rest[None], batch, axis=0),
        )

    def field(self, path: str) -> np.ndarray:
        return {"translation": self.translation, "rotation": self.rotation, "scale": self.scale}[path]


def sample(clip: Clip | None, skeleton: Skeleton, times, mode: str = "auto") -> LocalPose:
    """Local pose of every joint at each time in ``times`` (scalar or (N,)); unanimated joints rest."""
    if mode not in MODES:
        raise ValueError(f"interpolation mode {mode!r}: expected one of {', '.join(MODES)}")
    t = np.atleast_1d(np.asarray(times, dtype=np.float64))
    out = LocalPose.rest(skeleton, len(t))
    if clip is not None:
        for track in clip.tracks:  # at most 9 tracks: one per (path, interpolation)
            out.field(track.path)[:, track.targets] = sample_track(track, t, mode)
        for track in clip.morph_tracks:  # one per (interpolation, target count)
            _sample_weights(track, skeleton, t, mode, out.weights)
    return out


def sample_weights(clip: Clip, skeleton: Skeleton, times, mode: str = "auto") -> np.ndarray:
    """The morph weights (N, S) alone (what ``sample`` gives as ``weights``), for a caller whose
    joints come from elsewhere (playback/kernel_path.py)."""
    t = np.atleast_1d(np.asarray(times, dtype=np.float64))
    out = np.repeat(skeleton.morph.rest[None], len(t), axis=0)
    for track in clip.morph_tracks:
        _sample_weights(track, skeleton, t, mode, out)
    return out


def _sample_weights(track: Track, skeleton: Skeleton, t: np.ndarray, mode: str, out: np.ndarray) -> None:
    """Scatter a weights track's (N, C, W) samples into the (N, S) slots of the nodes it drives."""
    layout = skeleton.morph
    width = track.values.shape[-1]
    fits = layout.count[track.targets] == width  # the reader drops channels that do not fit
    if not np.any(fits):
        return
    slots = layout.start[track.targets[fits]][:, None] + np.arange(width)
    out[:, slots] = sample_track(track, t, mode)[:, fits]


def sample_track(track: Track, t: np.ndarray, mode: str = "auto") -> np.ndarray:
    """Values (N, C, D) of every channel of ``track`` at times t (N,)."""
    interp = _effective(track.interpolation, mode)
    k0, k1, u, dt = _locate(track, t)
    cubic_data = track.interpolation == "CUBICSPLINE"
    vals = track.values[:, 1] if cubic_data else track.values
    is_rot = track.path == "rotation"

    if interp == "STEP":
        return vals[np.where(u < 1.0, k0, k1)]
    if interp == "NEAREST":
        return vals[np.where(u <= 0.5, k0, k1)]
    if interp == "LINEAR":
        a, b = vals[k0], vals[k1]
        if is_rot:
            res = quat.slerp(a, b, u)
            return np.where((u >= 1.0)[..., None], b, res)
        return a + (b - a) * u[..., None]
    if interp == "CUBICSPLINE":
        # glTF: tangents are per second; scale them by the key interval.
        p0, p1 = vals[k0], vals[k1]
        m0 = track.values[k0, 2] * dt[..., None]
        m1 = track.values[k1, 0] * dt[..., None]
        res = hermite(p0, m0, p1, m1, u)
        return quat.normalize(res) if is_rot else res
    # CATMULL_ROM: C1 cubic through linearly keyed data.
    return _catmull_rom(track, vals, k0, k1, u, dt, is_rot)


def _effective(file_interp: str, mode: str) -> str:
    if mode == "auto":
        return file_interp
    if mode == "nearest":
        return "NEAREST"
    if mode == "linear":
        return "LINEAR"
    return "CUBICSPLINE" if file_interp == "CUBICSPLINE" else "CATMULL_ROM"


def _locate(track: Track, t: np.ndarray):
    """Key interval (k0, k1), fraction u in [0, 1] and interval length, each (N, C)."""
    tc = np.clip(t[:, None], track.first, track.last)
    idx = np.searchsorted(track.search, tc + track.channel_base, side="right") - 1
    starts, ends = track.starts, track.ends
    k0 = np.clip(idx, starts, np.maximum(starts, ends - 2))
    k1 = np.minimum(k0 + 1, ends - 1)
    t0 = track.times[k0]
    dt = track.times[k1] - t0
    pos = dt > 0
    u = np.where(pos, (tc - t0) / np.where(pos, dt, 1.0), 0.0)
    return k0, k1, np.clip(u, 0.0, 1.0), dt


def hermite(p0, m0, p1, m1, u):
    """Cubic Hermite basis (glTF spec, Appendix C); u (N, C), points (N, C, D)."""
    u = u[..., None]
    u2, u3 = u * u, u * u * u
    return ((2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0
            + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1)


def _catmull_rom(track: Track, vals, k0, k1, u, dt, is_rot):
    starts, last = track.starts, track.ends - 1
    km = np.maximum(k0 - 1, starts)
    kp = np.minimum(k1 + 1, last)
    times = track.times
    a, b, am, bp = vals[k0], vals[k1], vals[km], vals[kp]
    if is_rot:  # keep the four keys in one hemisphere so the curve takes the short way
        b = quat.align_hemisphere(b, a)
        am = quat.align_hemisphere(am, a)
        bp = quat.align_hemisphere(bp, b)
    span0 = times[k1] - times[km]
    span1 = times[kp] - times[k0]
    # Velocity at each key from its neighbours, times the interval: C1 across keys.
    s0 = np.where(span0 > 0, dt / np.where(span0 > 0, span0, 1.0), 0.0)[..., None]
    s1 = np.where(span1 > 0, dt / np.where(span1 > 0, span1, 1.0), 0.0)[..., None]
    res = hermite(a, (b - am) * s0, b, (bp - a) * s1, u)
    if is_rot:
        res = quat.normalize(res)
        return np.where((u >= 1.0)[..., None], vals[k1], res)
    return res
