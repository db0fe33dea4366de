"""A crowd of N characters per frame: each mixes K clips (two for a cross-fade) at its own times
and weights with the shake on every joint, down to float32 palettes ready to upload.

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
from .mesh import Skin
from .pose import pose_from_local
from .procedural import apply_offsets
from .sampling import sample
from .skeleton import Skeleton

PATH_ID = {"translation": 0, "rotation": 1, "scale": 2}
PATH_OFFSET = (0, 3, 7)  # where translation, rotation and scale sit in a joint's 10 rest values
# channel kinds, each one contiguous run of a key block; NEAR and the Catmull-Rom pair CR3 / CRQ
# only come from an --interp override (sampling._effective)
STEP, LIN3, LINQ, CUB3, CUBQ, NEAR, CR3, CRQ = range(8)


def _kind(interpolation: str, rotation: bool, mode: str) -> tuple[int, bool]:
    """(kernel kind, whether it reads a CUBICSPLINE track's (in, value, out) triples) for a track."""
    cubic = interpolation == "CUBICSPLINE"
    if mode == "nearest":
        return NEAR, False
    if mode == "linear" or (mode == "auto" and interpolation == "LINEAR"):
        return (LINQ if rotation else LIN3), False
    if cubic:  # auto or cubic on a CUBICSPLINE track: its own tangents
        return (CUBQ if rotation else CUB3), True
    if mode == "cubic":
        return (CRQ if rotation else CR3), False
    return STEP, False


SIMD_RUN = 8  # LIN3 values and LINQ quaternions are padded to whole vector loops (no scalar tail)


def _block_columns(chans: list, spos: int, slot_of: np.ndarray) -> tuple[list, np.ndarray]:
    """One timeline's key-block columns grouped by kind, and the kinds row of offsets.

    Records in ``slot_of`` where each channel's components land in the sampled buffer (which
    starts at ``spos`` for this timeline). LINQ holds the x of every quaternion, then the y, z
    and w; it and LIN3 are padded to a multiple of SIMD_RUN (identity quaternions, zeros).
    """
    chans = sorted(chans, key=lambda ch: ch[0])  # stable: file order within a kind
    columns, pos, row = [], 0, np.zeros(9, np.int64)
    for kind in range(8):
        group = [ch for ch in chans if ch[0] == kind]
        if kind == LINQ and group:
            m = -(-len(group) // SIMD_RUN) * SIMD_RUN
            quats = np.zeros((len(group[0][4]), 4, m))
            quats[:, 3] = 1.0
            quats[:, :, :len(group)] = np.stack([ch[4] for ch in group], axis=2)
            columns.append(quats.reshape(-1, 4 * m))
            for q, (_, target, _, _, _) in enumerate(group):
                slot_of[target, 3:7] = spos + pos + q + m * np.arange(4)
            pos += 4 * m
        else:
            for _, target, path, value_at, vals in group:
                width = 4 if path == 1 else 3
                at = PATH_OFFSET[path]
                slot_of[target, at:at + width] = spos + pos + value_at + np.arange(width)
                columns.append(vals)
                pos += vals.shape[1]
            if kind == LIN3 and (pos - row[LIN3]) % SIMD_RUN:
                pad = SIMD_RUN - (pos - row[LIN3]) % SIMD_RUN
                columns.append(np.zeros((len(group[0][4]), pad)))
                pos += pad
        row[kind + 1:] = pos
    return columns, row


@dataclass(frozen=True)
class PackedClip:
    """Every channel of a clip as flat float64 / int64 arrays, laid out for the compiled kernel.

    Channels with identical key times share a timeline l: keys times[lstart[l]:lend[l]],
    one search per frame (none at all where they are evenly spaced, ``lstep[l]`` > 0).
    Key k of timeline l is one block of ``bstride[l]`` floats at lvoff[l] + k * bstride[l]
    holding every channel of that timeline, grouped by kind: block offsets
    kinds[l, i]:kinds[l, i+1] are kind i (STEP, LIN3, LINQ, CUB3, CUBQ, NEAR, CR3, CRQ; a
    CUBICSPLINE channel is its in / value / out triple; LINQ holds the x of all its quaternions,
    then the y, z and w, so that the kernel slerps them side by side). Sampling writes a
    same-shaped block at sbase[l] of a sampled buffer, which ends with the rest pose (10 values
    per joint); ``joint_map[j, c]`` is the slot joint j's component c (T xyz, R xyzw, S xyz) is
    read from, sampled or rest. float64 like the reference (float32 storage measured 7% slower).
    """

    lstart: np.ndarray
    lend: np.ndarray
    lstep: np.ndarray
    times: np.ndarray
    bstride: np.ndarray
    lvoff: np.ndarray
    sbase: np.ndarray
    kinds: np.ndarray  # (L, 9) int64
    values: np.ndarray
    joint_map: np.ndarray  # (J, 10) int64: the slot of each of a joint's T, R, S components
    sampled_size: int  # the sampled buffer's length, rest pose included

    @classmethod
    def pack(cls, clip: Clip, joint_count: int, mode: str = "auto") -> PackedClip:
        """``mode``: the --interp override (sampling.MODES), resolved per track at pack time."""
        lines, line_of, members = [], {}, []
        for tr in clip.tracks:
            kind, triples = _kind(tr.interpolation, tr.path == "rotation", mode)
            for c, target in enumerate(tr.targets):
                a, b = tr.offsets[c], tr.offsets[c + 1]
                key = tr.times[a:b].tobytes()
                if key not in line_of:
                    line_of[key] = len(lines)
                    lines.append(tr.times[a:b])
                    members.append([])
                vals = tr.values[a:b]  # (K, D) or (K, 3, D) for CUBICSPLINE
                if vals.ndim == 3 and not triples:
                    vals = vals[:, 1]  # the key values without their tangents
                vals = vals.reshape(b - a, -1)
                value_at = vals.shape[1] // 3 if triples else 0
                members[line_of[key]].append((kind, int(target), PATH_ID[tr.path], value_at, vals))
        kinds = np.zeros((len(lines), 9), np.int64)
        slot_of = np.full((joint_count, 10), -1, np.int64)
        blocks, lvoff, sbase, bstride = [], [], [], []
        vpos = spos = 0
        for li, chans in enumerate(members):
            columns, kinds[li] = _block_columns(chans, spos, slot_of)
            pos = kinds[li, -1]
            block = np.concatenate(columns, axis=1)  # (K, width)
            blocks.append(block.reshape(-1))
            lvoff.append(vpos)
            sbase.append(spos)
            bstride.append(pos)
            vpos += block.size
            spos += pos
        rest = spos + 10 * np.arange(joint_count)[:, None] + np.arange(10)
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
        return cls(lstart=ints(lstart), lend=ints(lstart) + ints(counts), lstep=np.asarray(steps, np.float64),
                   times=np.concatenate(lines) if lines else np.zeros(0), bstride=ints(bstride), lvoff=ints(lvoff),
                   sbase=ints(sbase), kinds=kinds,
                   values=np.concatenate(blocks).astype(np.float64) if blocks else np.zeros(0),
                   joint_map=np.where(slot_of >= 0, slot_of, rest), sampled_size=spos + 10 * joint_count)


class CrowdPipeline:
    """N characters a frame, each mixing the same K clips at its own clip times and weights, with
    the shake on every joint, down to float32 palettes ready to upload.

    ``CrowdPipeline(skeleton, skin, clip_a, clip_b, ...)`` is the two-clip cross-fade (``evaluate``);
    ``CrowdPipeline.mixing(skeleton, skin, clips, ...)`` takes any K >= 1 clips (``mix``: (N, K)
    times and weights, as blending.mix weighs them: the rest pose fills what they leave below 1).
    Both run the compiled kernel when numba is there (``backend``), else the numpy reference.
    ``prepare(n)`` gives a call made once and reused every frame (CrowdFrame), the cheapest
    way to drive a few characters.
    """

    def __init__(self, skeleton: Skeleton, skin: Skin, clip_a: Clip, clip_b: Clip,
                 modifiers: np.ndarray, trans, rot, unit: float, backend: str = "auto",
                 threads: int | None = None, interp: str = "auto"):
        self._setup(skeleton, skin, [clip_a, clip_b], modifiers, trans, rot, unit, backend, threads, interp)

    @classmethod
    def mixing(cls, skeleton: Skeleton, skin: Skin, clips: list, modifiers: np.ndarray, trans, rot, unit: float,
               backend: str = "auto", threads: int | None = None, interp: str = "auto") -> CrowdPipeline:
        """A pipeline over K = len(clips) clip slots (a clip may fill several)."""
        if not clips:
            raise ValueError("a crowd pipeline needs at least one clip")
        self = cls.__new__(cls)
        self._setup(skeleton, skin, list(clips), modifiers, trans, rot, unit, backend, threads, interp)
        return self

    def _setup(self, skeleton, skin, clips, modifiers, trans, rot, unit, backend, threads, interp):
        self.skeleton, self.skin = skeleton, skin
        self.clips = clips
        self.clip_a, self.clip_b = clips[0], clips[-1]
        self.modifiers = np.ascontiguousarray(modifiers, np.float64)
        self.trans = np.asarray(trans, np.float64)
        self.rot = np.asarray(rot, np.float64)
        self.unit = float(unit)
        self.interp = interp  # sampling.MODES: the file's interpolation or an override
        self.kernel = None
        if backend in ("auto", "numba"):
            try:
                from . import crowd_kernel
            except ImportError:
                if backend == "numba":
                    raise
            else:
                packed = {}  # one packing per distinct clip
                for c in clips:
                    if id(c) not in packed:
                        packed[id(c)] = PackedClip.pack(c, skeleton.joint_count, interp)
                self.kernel = crowd_kernel.CrowdKernel(self, [packed[id(c)] for c in clips], threads)
        self.backend = "numba" if self.kernel is not None else "numpy"

    def evaluate(self, time_a: np.ndarray, time_b: np.ndarray, weight_b: np.ndarray,
                 shake: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Palettes (N, S, 4, 4) float32 of the two-clip cross-fade.

        time_a, time_b: clip times (N,); weight_b: B's cross-fade weight (N,);
        shake: per instance factor * (1 - fade) (N,), times the per-joint modifiers.
        """
        if len(self.clips) != 2:
            raise ValueError(f"evaluate is the two-clip form; this pipeline mixes {len(self.clips)}: use mix")
        n = len(shake)
        if not len(time_a) == len(time_b) == len(weight_b) == n:
            raise ValueError("time_a, time_b, weight_b and shake must have one value per instance")
        times = np.empty((n, 2))
        times[:, 0], times[:, 1] = time_a, time_b
        weights = np.empty((n, 2))
        weights[:, 1] = weight_b
        weights[:, 0] = 1.0 - weights[:, 1]
        return self.mix(times, weights, shake, out)

    def mix(self, times: np.ndarray, weights: np.ndarray, shake: np.ndarray,
            out: np.ndarray | None = None) -> np.ndarray:
        """Palettes (N, S, 4, 4) float32: instance i mixes clip k at times[i, k] with weight
        weights[i, k] ((N, K) each), then the shake factor shake[i] times the per-joint modifiers."""
        if self.kernel is not None:
            return self.kernel.mix(times, weights, shake, out)
        got = self.reference_mix(times, weights, shake)
        if out is None:
            return got
        out[...] = got
        return out

    def prepare(self, n: int):
        """A CrowdFrame for n instances: fill its times / weights / shake in place, call it, read out."""
        if self.kernel is not None:
            return self.kernel.prepare(n)
        return _ReferenceFrame(self, n)

    def reference(self, time_a, time_b, weight_b, shake) -> np.ndarray:
        """The two-clip cross-fade on the pure-numpy path."""
        w = np.asarray(weight_b, np.float64)
        return self.reference_mix(np.stack([time_a, time_b], axis=1), np.stack([1.0 - w, w], axis=1), shake)

    def reference_mix(self, times, weights, shake) -> np.ndarray:
        """The pure-numpy path: the single-character pipeline (anim.pose) with a leading N axis."""
        sk = self.skeleton
        times, weights = np.asarray(times, np.float64), np.asarray(weights, np.float64)
        local = mix([sample(c, sk, times[:, k], self.interp) for k, c in enumerate(self.clips)],
                    [weights[:, k:k + 1] for k in range(len(self.clips))], sk)
        f = np.asarray(shake, np.float64)[:, None] * self.modifiers[None, :]
        return pose_from_local(sk, [self.skin], local,
                               on_local=lambda m: apply_offsets(m, f, self.trans, self.rot, self.unit)).palettes[0]


class _ReferenceFrame:
    """CrowdFrame's interface over the numpy reference (no numba)."""

    def __init__(self, pipe: CrowdPipeline, n: int):
        k = len(pipe.clips)
        self.pipe = pipe
        self.times, self.weights, self.shake = np.zeros((n, k)), np.zeros((n, k)), np.zeros(n)
        self.out = np.zeros((n, len(pipe.skin.joints), 4, 4), np.float32)

    def __call__(self) -> np.ndarray:
        self.out[...] = self.pipe.reference_mix(self.times, self.weights, self.shake)
        return self.out
