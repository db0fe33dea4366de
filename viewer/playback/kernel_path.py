"""The fast path for one character: the crowd's compiled kernel (anim/crowd_kernel.py) with N = 1.

The kernel does what the numpy reference does for up to two mixed clips and one
shake, to float32 palettes, in ~0.01 ms instead of ~0.4 ms. ``unsupported``
is the one place that decides when it may run: anything it lacks (springs,
noise, an active trigger, layers, a forced interpolation, base weights that
leave room for the rest pose, several skins, a static mesh) sends the frame to
the reference, with the reason the panel shows.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..anim.pose import Pose
from ..model import Model

if TYPE_CHECKING:
    from .engine import Engine

_UNAVAILABLE: list[str] = []  # why numba cannot load, once per process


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
        self._pipe = None
        self._key = None
        self._bind = None
        self.static = self._model_reason(model)

    @staticmethod
    def _model_reason(model: Model) -> str | None:
        if len(model.skins) != 1:
            return f"{len(model.skins)} skins"
        if any(m.in_scene and m.skin != 0 for m in model.meshes):
            return "an unskinned mesh"
        if any(c.morph_tracks for c in model.clips):  # the kernel samples no weights channels
            return "animated morph weights"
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
            (st.interp != "auto", f"interpolation forced to {st.interp}"),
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
        if len(base) > 2:
            return f"{len(base)} clips mixed"
        if abs(sum(x.weight for x in base) - 1.0) > 1e-9:
            return "base weights below 1"
        if _pipeline_class() is None:
            return _UNAVAILABLE[0]
        return None

    def _pipeline(self, engine, clip_a, clip_b):
        st = engine.state
        if st.shake_enabled:
            sh = st.shake
            mods = engine.shake_modifiers(sh)
            key = (id(clip_a), id(clip_b), mods.tobytes(), tuple(sh.trans), tuple(sh.rot))
        else:
            mods, sh, key = None, None, (id(clip_a), id(clip_b))
        if key != self._key:
            skel, skin = self.model.skeleton, self.model.skins[0]
            if mods is None:
                mods, trans, rot = np.zeros(skel.joint_count), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
            else:
                trans, rot = sh.trans, sh.rot
            self._pipe = _pipeline_class()(skel, skin, clip_a, clip_b, mods, trans, rot, engine.unit,
                                           backend="numba")
            self._key = key
        return self._pipe

    def evaluate(self, engine: Engine, t: float) -> Pose:
        from ..anim.procedural import shake_factor

        st = engine.state
        base = engine.mixer().base(t)
        a, b = base[0], base[-1]
        weight_b = b.weight if len(base) == 2 else 0.0
        pipe = self._pipeline(engine, a.clip, b.clip)
        shake = float(shake_factor(t, st.shake.speed, st.shake.amplitude)) * (1.0 - st.shake.fade) \
            if st.shake_enabled else 0.0
        palette = pipe.evaluate(np.array([a.time]), np.array([b.time]), np.array([weight_b]), np.array([shake]))
        skin = self.model.skins[0]
        if self._bind is None:
            self._bind = np.linalg.inv(skin.inverse_bind)
        world = np.full((1, self.model.skeleton.joint_count, 4, 4), np.nan)
        world[0, skin.joints] = palette[0].astype(np.float64) @ self._bind  # world = palette @ bind
        return Pose(local=None, world=world, palettes=[palette])
