"""A crowd's poses per frame: each visible instance's clip at its own time with its own shake, as
world-space palettes (the instance's placement folded in) ready for one palette texture.

One CrowdPipeline (the compiled kernel, or the numpy reference) per clip the crowd uses; the
instances playing a clip are evaluated together, so the Python work per frame is one call per
clip, never one per character.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .crowd import CrowdPipeline
from .crowd_layout import CrowdLayout


@dataclass(frozen=True)
class CrowdShake:
    """The shake every instance plays (its own amplitude, phase and rate come from the layout)."""

    modifiers: np.ndarray  # (J,) per joint
    trans: tuple
    rot: tuple
    speed: float
    amplitude: float  # times (1 - fade)


class CrowdAnimation:
    def __init__(self, skeleton, skin, clips: list, layout: CrowdLayout, shake: CrowdShake, unit: float,
                 backend: str = "auto", threads: int | None = None, interp: str = "auto"):
        if not clips:
            raise ValueError("a crowd needs at least one clip")
        self.skin, self.clips, self.layout, self.shake = skin, clips, layout, shake
        # one clip slot each: a clip alone samples once per instance
        self.pipelines = [CrowdPipeline.mixing(skeleton, skin, [c], shake.modifiers, shake.trans, shake.rot, unit,
                                               backend, threads=threads, interp=interp) for c in clips]
        self.backend = self.pipelines[0].backend

    def clip_times(self, now: float, index: np.ndarray) -> np.ndarray:
        """(M,) each instance's time in its own clip (looping)."""
        lay = self.layout
        t = lay.phase[index] + now * lay.speed[index]
        start = np.array([c.start for c in self.clips])[lay.clip[index]]
        length = np.maximum(np.array([c.duration - c.start for c in self.clips])[lay.clip[index]], 1e-9)
        return start + np.mod(t - start, length)

    def shake_factors(self, now: float, index: np.ndarray) -> np.ndarray:
        lay, sh = self.layout, self.shake
        t = lay.phase[index] + now
        return np.cos(t * sh.speed * lay.shake_rate[index] + lay.shake_phase[index]) \
            * sh.amplitude * lay.shake_amplitude[index]

    def palettes(self, now: float, index: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """(M, K, 4, 4) float32 world-space palettes of instances ``index``, in that order."""
        m = len(index)
        if out is None:
            out = np.empty((m, len(self.skin.joints), 4, 4), np.float32)
        times, shake = self.clip_times(now, index), self.shake_factors(now, index)
        place = self.layout.matrices(index)
        clip_of = self.layout.clip[index]
        for c, pipe in enumerate(self.pipelines):  # one batched call per clip
            sel = np.flatnonzero(clip_of == c)
            if len(sel):
                local = pipe.mix(times[sel, None], np.ones((len(sel), 1)), shake[sel])
                out[sel] = np.matmul(place[sel, None], local)
        return out
