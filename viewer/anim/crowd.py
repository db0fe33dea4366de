"""A crowd of N characters per frame: each cross-fades two clips at its own time with the
shake on every joint, down to float32 palettes ready to upload.

``CrowdPipeline.evaluate`` runs either the pure-numpy reference (the same
functions as the single-character engine, with a leading N axis) or, when
numba is available, one fused compiled kernel (viewer.anim.crowd_kernel) that
must agree with the reference (tests/anim/test_crowd.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .blending import mix
from .clip import Clip
from .hierarchy import local_matrices, local_to_world
from .mesh import Skin
from .procedural import apply_offsets
from .sampling import sample
from .skeleton import Skeleton
from .skinning import palette

PATH_ID = {"translation": 0, "rotation": 1, "scale": 2}
INTERP_ID = {"STEP": 0, "LINEAR": 1, "CUBICSPLINE": 2}


@dataclass(frozen=True)
class PackedClip:
    """Every channel of a clip as flat arrays, for the compiled kernel.

    Channel c animates joint ``target[c]`` along ``path[c]``; its key times are
    timeline ``line[c]``: times[lstart[l]:lend[l]]. Channels with identical key
    times share one timeline (exported clips usually key every channel alike),
    so a frame does one key search per timeline, not per channel, and none at
    all where the keys are evenly spaced (``lstep[l]`` > 0).

    Values are stored key-major per timeline: key k of timeline l is one block
    of ``bstride[l]`` floats at lvoff[l] + k * bstride[l] holding every channel
    of that timeline (channel c at ``coff[c]``, 3 * D floats for CUBICSPLINE's
    in / value / out, D otherwise). Sampling a time then reads two adjacent
    blocks instead of two keys scattered per channel. float64, like the
    reference (float32 storage measured 7% slower: a conversion per load).
    """

    path: np.ndarray
    interp: np.ndarray
    target: np.ndarray
    line: np.ndarray
    coff: np.ndarray
    values: np.ndarray
    lstart: np.ndarray
    lend: np.ndarray
    lstep: np.ndarray  # key spacing of an evenly keyed timeline, else 0
    lvoff: np.ndarray
    bstride: np.ndarray
    times: np.ndarray

    @classmethod
    def pack(cls, clip: Clip) -> PackedClip:
        chans, lines, line_of = [], [], {}
        for tr in clip.tracks:
            for c, target in enumerate(tr.targets):
                a, b = tr.offsets[c], tr.offsets[c + 1]
                key = tr.times[a:b].tobytes()
                if key not in line_of:
                    line_of[key] = len(lines)
                    lines.append(tr.times[a:b])
                vals = tr.values[a:b].reshape(b - a, -1)  # (K, D) or (K, 3 * D)
                chans.append((PATH_ID[tr.path], INTERP_ID[tr.interpolation], int(target), line_of[key], vals))
        coff = np.zeros(len(chans), np.int64)
        blocks, bstride, lvoff = [], [], []
        pos = 0
        for li in range(len(lines)):
            members = [i for i, ch in enumerate(chans) if ch[3] == li]
            width = 0
            for i in members:
                coff[i] = width
                width += chans[i][4].shape[1]
            block = np.concatenate([chans[i][4] for i in members], axis=1)  # (K, width)
            blocks.append(block.reshape(-1))
            bstride.append(width)
            lvoff.append(pos)
            pos += block.size
        counts = [len(t) for t in lines]
        lstart = np.concatenate([[0], np.cumsum(counts)[:-1]]) if lines else np.zeros(0)
        steps = []
        for t in lines:
            # near-even keys (float32 times of k / fps) qualify: the index is only a first guess,
            # an exact fix-up follows, so being within a quarter step keeps it one or two probes
            step = (t[-1] - t[0]) / (len(t) - 1) if len(t) > 1 else 0.0
            grid = t[0] + step * np.arange(len(t))
            even = step > 0 and np.abs(t - grid).max() < 0.25 * step
            steps.append(float(step) if even else 0.0)
        ints = lambda v: np.asarray(v, np.int64)  # noqa: E731
        return cls(path=ints([c[0] for c in chans]), interp=ints([c[1] for c in chans]),
                   target=ints([c[2] for c in chans]), line=ints([c[3] for c in chans]), coff=coff,
                   values=np.concatenate(blocks).astype(np.float64) if blocks else np.zeros(0, np.float64),
                   lstart=ints(lstart), lend=ints(lstart) + ints(counts), lstep=np.asarray(steps, np.float64),
                   lvoff=ints(lvoff), bstride=ints(bstride),
                   times=np.concatenate(lines) if lines else np.zeros(0))


class CrowdPipeline:
    def __init__(self, skeleton: Skeleton, skin: Skin, clip_a: Clip, clip_b: Clip,
                 modifiers: np.ndarray, trans, rot, unit: float, backend: str = "auto"):
        self.skeleton, self.skin = skeleton, skin
        self.clip_a, self.clip_b = clip_a, clip_b
        self.modifiers = np.ascontiguousarray(modifiers, np.float64)
        self.trans = np.asarray(trans, np.float64)
        self.rot = np.asarray(rot, np.float64)
        self.unit = float(unit)
        self.kernel = None
        if backend in ("auto", "numba"):
            try:
                from . import crowd_kernel
            except ImportError:
                if backend == "numba":
                    raise
            else:
                self.kernel = crowd_kernel.CrowdKernel(self, PackedClip.pack(clip_a), PackedClip.pack(clip_b))
        self.backend = "numba" if self.kernel is not None else "numpy"

    def evaluate(self, time_a: np.ndarray, time_b: np.ndarray, weight_b: np.ndarray,
                 shake: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Palettes (N, K, 4, 4) float32.

        time_a, time_b: clip times (N,); weight_b: B's cross-fade weight (N,);
        shake: per instance factor * (1 - fade) (N,), times the per-joint modifiers.
        """
        if self.kernel is not None:
            return self.kernel(time_a, time_b, weight_b, shake, out)
        return self.reference(time_a, time_b, weight_b, shake)

    def reference(self, time_a, time_b, weight_b, shake) -> np.ndarray:
        """The pure-numpy path: the single-character functions with a leading N axis."""
        sk = self.skeleton
        w = np.asarray(weight_b, np.float64)[:, None]
        pose = mix([sample(self.clip_a, sk, time_a), sample(self.clip_b, sk, time_b)], [1.0 - w, w], sk)
        local = local_matrices(sk, pose.translation, pose.rotation, pose.scale)
        f = np.asarray(shake, np.float64)[:, None] * self.modifiers[None, :]
        apply_offsets(local, f, self.trans, self.rot, self.unit)
        world = local_to_world(sk, local)
        return palette(world, self.skin.joints, self.skin.inverse_bind)
