"""The fast path for one character: the crowd's compiled kernel (anim/crowd_kernel.py) with N = 1.

The kernel does what the numpy reference does for any number of mixed clips (one slot each,
their weights as blending.mix weighs them: the rest pose fills what they leave below 1), the
shake and any --interp mode, to float32 palettes, in a few microseconds instead of ~0.4 ms;
animated morph weights are sampled and mixed beside it in numpy (the weights tracks alone).
``unsupported`` is the one place that decides when it may run: anything it lacks (springs,
noise, an active trigger, masked / additive layers, root motion, foot locking and look-at,
which edit the mixed local pose the kernel never builds, several skins, a static mesh) sends
the frame to the reference, with the reason the panel shows.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..anim.pose import Pose
from ..anim.sampling import sample_weights
from ..model import Model

if TYPE_CHECKING:
    from .engine import Engine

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
    def __init__(self, model: Model):
        self.model = model
        self._calls: dict = {}  # (clip ids, interp, shake) -> a prepared one-character kernel call
        self._base = None  # (engine, t, the mix actions) that unsupported found at t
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

    def unsupported(self, engine: Engine, t: float) -> str | None:
        """None where the kernel computes this frame exactly as the reference would; else why not."""
        from .engine import envelope

        st = engine.state
        reasons = [
            (self.static is not None, self.static),
            (st.spring.enabled, "springs"),
            (st.noise.enabled, "noise"),
            (engine.motion.active(), "root motion / IK layers"),
            (any(envelope(t - x.start, x.duration) > 0 for x in st.triggers), "a triggered shake"),
        ]
        for on, why in reasons:
            if on:
                return why
        mixer = engine.mixer()
        if mixer.layers(t):
            return "a masked or additive layer"
        base = mixer.base(t)
        if not base:
            return "the rest pose"
        self._base = (engine, t, base)  # evaluate(engine, t), which follows, reuses it
        if _pipeline_class() is None:
            return _UNAVAILABLE[0]
        return None

    def _call(self, engine, clips: list):
        """The prepared kernel call for these clip slots, the state's interpolation and shake."""
        st = engine.state
        if st.shake_enabled:
            sh = st.shake
            mods = engine.shake_modifiers(sh)
            shake_key = (mods.tobytes(), tuple(sh.trans), tuple(sh.rot))
        else:
            mods, sh, shake_key = None, None, None
        key = (tuple(id(c) for c in clips), st.interp, shake_key)
        call = self._calls.get(key)
        if call is None:
            skel, skin = self.model.skeleton, self.model.skins[0]
            if mods is None:
                mods, trans, rot = np.zeros(skel.joint_count), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
            else:
                trans, rot = sh.trans, sh.rot
            pipe = _pipeline_class().mixing(skel, skin, clips, mods, trans, rot, engine.unit, backend="numba",
                                            interp=st.interp)
            if len(self._calls) >= PIPELINES_KEPT:
                self._calls.clear()
            call = self._calls[key] = (pipe.prepare(1), list(clips))  # the clips kept: their ids are the key
        return call[0]

    def evaluate(self, engine: Engine, t: float) -> Pose:
        from ..anim.procedural import shake_factor

        st = engine.state
        known = self._base
        self._base = None
        base = known[2] if known is not None and known[0] is engine and known[1] == t else engine.mixer().base(t)
        frame = self._call(engine, [x.clip for x in base])
        for k, x in enumerate(base):
            frame.times[0, k], frame.weights[0, k] = x.time, x.weight
        frame.shake[0] = float(shake_factor(t, st.shake.speed, st.shake.amplitude)) * (1.0 - st.shake.fade) \
            if st.shake_enabled else 0.0
        palette = frame().copy()  # the frame's buffer is reused: a pose outlives the next frame
        return Pose(local=None, world=frame.world()[None], palettes=[palette],
                    morph_weights=self._morph_weights(base, st.interp))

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
