"""A blend space per character of a crowd: N inputs in, (N, K) weights and clip times out.

The crowd kernel mixes K clip slots per character from (N, K) times and weights; this fills
them for a blend space (anim/blend_space.py) whose samples are those K clips, each character
with its own input and its own clock. Sync is anim/sync.py's, in closed form for a held input:
the leader (highest weight) plays at its own pace scaled to the weight-averaged cycle, so its
unwrapped time is start + t x len / cycle, and every clip reads the shared position through
its marker map (phase: one marker at each clip's start). This equals stepping a SyncGroup
with the same weights (tests/anim/test_crowd_blend.py), for all N at once.
"""

from __future__ import annotations

import numpy as np

from .sync import SyncGroup, Track


class CrowdBlend:
    def __init__(self, space, tracks: list[Track], sync: str = "phase"):
        self.space = space  # BlendSpace1D or BlendSpace2D over the K clips, in slot order
        self.group = SyncGroup(tracks, sync)  # its marker maps, shared by every character
        self.tracks = tracks
        self.sync = sync
        self._weights: np.ndarray | None = None
        self._inputs: np.ndarray | None = None

    def weights(self, inputs: np.ndarray) -> np.ndarray:
        """(N, K) weights for (N, D) inputs (cached while the inputs stay the same)."""
        inputs = np.asarray(inputs, np.float64).reshape(len(inputs), -1)
        if self._inputs is None or self._inputs.shape != inputs.shape or not np.array_equal(self._inputs, inputs):
            self._weights = np.stack([self.space.weights(*row) for row in inputs])
            self._inputs = inputs.copy()
        return self._weights

    def times(self, clock: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """(N, K) clip times for each character at its own clock (N,) seconds, under (N, K) weights
        held since its clock's 0."""
        clock = np.asarray(clock, np.float64)
        n, k = weights.shape
        out = np.empty((n, k))
        starts = np.array([t.start for t in self.tracks])
        lengths = np.array([t.length for t in self.tracks])
        rates = np.array([t.rate for t in self.tracks])
        if self.sync == "none":  # each clip on its own clock
            safe = np.where(lengths > 0, lengths, 1.0)
            return np.where(lengths > 0, starts + np.mod(clock[:, None] * rates, safe), starts)
        cycle = (weights * (lengths / rates)[None, :]).sum(axis=1) / np.maximum(weights.sum(axis=1), 1e-300)
        leader = np.argmax(weights, axis=1)
        s = np.empty(n)
        for j in np.unique(leader):
            sel = leader == j
            m = self.group.maps[j]
            s0 = _position(m, np.full(sel.sum(), m.track.start))
            u = _unwrapped(m, s0) + clock[sel] * m.track.length / cycle[sel]
            s[sel] = _position(m, u)
        for j, m in enumerate(self.group.maps):
            out[:, j] = _time(m, s)
        return out


def _position(m, u: np.ndarray) -> np.ndarray:
    """MarkerMap.position for an array of unwrapped clip times."""
    length = m.track.length
    if length <= 0:
        return np.zeros_like(u)
    cycle, rel = np.divmod(u - m.knots[0], length)
    v = m.knots[0] + rel
    k = np.clip(np.searchsorted(m.knots, v, side="right") - 1, 0, m.count - 1)
    seg = m.knots[k + 1] - m.knots[k]
    f = np.clip(np.where(seg > 0, (v - m.knots[k]) / np.where(seg > 0, seg, 1.0), 0.0), 0.0, 1.0)
    return cycle * m.count + k + f


def _unwrapped(m, s: np.ndarray) -> np.ndarray:
    cycle, pos = np.divmod(s, m.count)
    k = np.minimum(pos.astype(np.int64), m.count - 1)
    f = pos - k
    return m.knots[k] + f * (m.knots[k + 1] - m.knots[k]) + cycle * m.track.length


def _time(m, s: np.ndarray) -> np.ndarray:
    tr = m.track
    if tr.length <= 0:
        return np.full_like(s, tr.start)
    return tr.start + np.mod(_unwrapped(m, s) - tr.start, tr.length)


class BlendAnimation:
    """CrowdAnimation's interface (``palettes``) for a crowd whose every character plays one blend
    space at its own input: one K-slot pipeline for all, each character on its own clock
    (layout phase + now x layout speed), its shake as the crowd's."""

    def __init__(self, skeleton, skin, blend: CrowdBlend, clips: list, inputs: np.ndarray, layout, shake,
                 unit: float, backend: str = "auto", threads: int | None = None, interp: str = "auto"):
        from .crowd import CrowdPipeline

        self.skin, self.clips, self.layout, self.shake, self.blend = skin, clips, layout, shake, blend
        self.inputs = np.asarray(inputs, np.float64).reshape(len(inputs), -1)  # (N, D), one per character
        self.weights = blend.weights(self.inputs)  # (N, K): held inputs, computed once
        self.pipelines = [CrowdPipeline.mixing(skeleton, skin, clips, shake.modifiers, shake.trans, shake.rot, unit,
                                               backend, threads=threads, interp=interp)]
        self.backend = self.pipelines[0].backend

    def clocks(self, now: float, index: np.ndarray) -> np.ndarray:
        lay = self.layout
        return lay.phase[index] + now * lay.speed[index]

    def shake_factors(self, now: float, index: np.ndarray) -> np.ndarray:
        lay, sh = self.layout, self.shake
        t = lay.phase[index] + now
        return np.cos(t * sh.speed * lay.shake_rate[index] + lay.shake_phase[index]) \
            * sh.amplitude * lay.shake_amplitude[index]

    def palettes(self, now: float, index: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """(M, S, 4, 4) float32 world-space palettes of instances ``index``, in that order."""
        weights = self.weights[index]
        times = self.blend.times(self.clocks(now, index), weights)
        local = self.pipelines[0].mix(times, weights, self.shake_factors(now, index))
        place = self.layout.matrices(index)
        if out is None:
            out = np.empty((len(index), len(self.skin.joints), 4, 4), np.float32)
        out[...] = np.matmul(place[:, None], local)
        return out
