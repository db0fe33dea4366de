"""The fast path for one character: the crowd's compiled kernel (anim/crowd_kernel.py) with N = 1.

The kernel does what the numpy reference does for any number of mixed clips (one slot each,
their weights as blending.mix weighs them: the rest pose fills what they leave below 1), the
shake and any --interp mode, to float32 palettes, in a few microseconds instead of ~0.4 ms;
animated morph weights are sampled and mixed beside it in numpy (the weights tracks alone).
``unsupported`` is the one place that decides when it may run, from the engine's resolved
frame (playback/resolved.Frame) and its list of layers: a layer on that the kernel does not
do (resolved.LAYERS says which: springs, noise, an active trigger, masked / additive layers,
root motion, foot locking and look-at, which edit the mixed local pose the kernel never
builds), or a model it cannot draw (several skins, a static mesh), sends the frame to the
reference, with the reason the panel shows. It reads the frame, never the Engine.
"""

from __future__ import annotations

import numpy as np

from ..anim.pose import Pose
from ..anim.sampling import sample_weights
from ..model import Model
from .resolved import LAYERS, Frame, Layer, kernel_lacks

_UNAVAILABLE: list[str] = []  # why numba cannot load, once per process
PIPELINES_KEPT = 16  # clip sets and shakes whose prepared kernels are kept (a cross-fade swaps sets)


def _pipeline_class():
    if _UNAVAILABLE:
        return None
    try:
        from ..anim import crowd_kernel  # noqa: F401  (numba: only imported when a frame needs it)
        from ..anim.crowd import CrowdPipeline
    except ImportError as e:
        _UNAVAILABLE.append(f"numba not importable: {e}")
        return None
    return CrowdPipeline


class KernelPath:
    """The compiled kernel for one character of ``model`` (shake offsets in ``unit``s), with the
    prepared calls it keeps per clip set, interpolation and shake."""

    def __init__(self, model: Model, unit: float):
        self.model = model
        self.unit = unit
        self._calls: dict = {}  # (clip ids, interp, shake) -> a prepared one-character kernel call
        self.static = self._model_reason(model)

    @staticmethod
    def _model_reason(model: Model) -> str | None:
        if len(model.skins) != 1:
            return f"{len(model.skins)} skins"
        if any(m.in_scene and m.skin != 0 for m in model.meshes):
            return "an unskinned mesh"
        try:
            np.linalg.inv(model.skins[0].inverse_bind)
        except np.linalg.LinAlgError:
            return "a singular inverse bind matrix"
        return None

    def unsupported(self, frame: Frame, layers: tuple[Layer, ...] = LAYERS) -> str | None:
        """None where the kernel computes this frame exactly as the reference would; else why not."""
        if self.static is not None:
            return self.static
        lacking = kernel_lacks(frame, layers)
        if lacking is not None:
            return lacking
        if not frame.base:
            return "the rest pose"
        if _pipeline_class() is None:
            return _UNAVAILABLE[0]
        return None

    def _call(self, frame: Frame, clips: list):
        """The prepared kernel call for these clip slots, the frame's interpolation and shake."""
        sh, mods = frame.shake, frame.shake_modifiers
        shake_key = (mods.tobytes(), tuple(sh.trans), tuple(sh.rot)) if sh is not None else None
        key = (tuple(id(c) for c in clips), frame.interp, shake_key)
        call = self._calls.get(key)
        if call is None:
            skel, skin = self.model.skeleton, self.model.skins[0]
            if sh is None:
                mods, trans, rot = np.zeros(skel.joint_count), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
            else:
                trans, rot = sh.trans, sh.rot
            pipe = _pipeline_class().mixing(skel, skin, clips, mods, trans, rot, self.unit, backend="numba",
                                            interp=frame.interp)
            if len(self._calls) >= PIPELINES_KEPT:
                self._calls.clear()
            call = self._calls[key] = (pipe.prepare(1), list(clips))  # the clips kept: their ids are the key
        return call[0]

    def pose(self, frame: Frame) -> Pose:
        """The frame drawn by the kernel (only after ``unsupported(frame)`` said None)."""
        base, sh = frame.base, frame.shake
        call = self._call(frame, [x.clip for x in base])
        for k, x in enumerate(base):
            call.times[0, k], call.weights[0, k] = x.time, x.weight
        call.shake[0] = float(frame.shake_factor) * frame.shake_strength if sh is not None else 0.0
        palette = call().copy()  # the call's buffer is reused: a pose outlives the next frame
        return Pose(local=None, world=call.world()[None], palettes=[palette],
                    morph_weights=self._morph_weights(base, frame.interp))

    def _morph_weights(self, base, interp: str) -> np.ndarray | None:
        """(1, S) morph weights mixed as blending.mix mixes them; None where no clip animates any."""
        if not any(x.clip.morph_tracks for x in base):
            return None
        layout = self.model.skeleton.morph
        total = sum(x.weight for x in base)
        rest_w = max(0.0, 1.0 - total)
        out = rest_w * layout.rest[None]
        for x in base:
            out = out + x.weight * sample_weights(x.clip, self.model.skeleton, [x.time], interp)
        return out / (total + rest_w)
