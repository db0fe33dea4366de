"""What the engine plays at one playback time, resolved once per evaluation, and its layers as data.

``Frame`` is built by Engine.resolve(t): the mixer (built once) with its base and its override /
add layers at t, the shake with its modifiers, the triggers audible at t with their envelopes,
noise, springs, the motion settings, the interpolation and the hand-set morph weights. The
kernel path's gate, the compiled kernel and the motion layers read this record, never the Engine.

``LAYERS`` is the list of layers the engine applies over the base mix, in the order the
reference path applies them. Each says when it is on in a frame and whether the compiled
kernel does it; the engine's reference path applies exactly these (by name) and the kernel
gate refuses the first one on that the kernel lacks, so a layer added here cannot be drawn by
the CLI and silently dropped by the window.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..anim.mixer import ClipAction, Mixer, Weighted
from .state import MotionSettings, NoiseParams, ShakeParams, SpringSettings

STAGES = ("pose", "local", "world", "morph")  # local TRS, local matrices, world matrices, the Pose's weights


def motion_active(m: MotionSettings) -> bool:
    """Whether root motion, foot locking or look-at edits the pose."""
    return m.root_motion != "clip" or m.foot_lock > 0 or m.look_at is not None


@dataclass(frozen=True)
class ActiveTrigger:
    """A triggered shake audible at the frame's time."""

    params: ShakeParams  # its shake, the amplitude scaled by the trigger's strength
    modifiers: np.ndarray  # (J,) per-bone factors
    time: float  # seconds since it started
    factor: float  # its shake's cos(time * speed) * amplitude
    envelope: float  # its fade in / hold / out at that time, > 0


@dataclass
class Frame:
    """Everything one evaluation at playback time ``t`` plays (see the module docstring)."""

    t: float
    mixer: Mixer
    base: list[Weighted]  # the mix actions audible at t
    layers: list[Weighted]  # the override / add actions audible at t
    interp: str
    shake: ShakeParams | None  # the continuous shake; None when off
    shake_modifiers: np.ndarray | None
    shake_factor: float  # cos(t * speed) * amplitude (0 when off)
    shake_strength: float  # 1 - its fade
    triggers: list[ActiveTrigger]
    noise: NoiseParams | None  # None when off
    springs: SpringSettings | None  # None when off or without a chain
    spring_dt: float | None  # None: springs simulated from 0; a number: stepped by it
    motion: MotionSettings
    morph_overrides: dict

    @property
    def current(self) -> ClipAction | None:
        """The base action that weighs most (the later one on a tie), as Mixer.current."""
        best = None
        for x in self.base:
            if best is None or x.weight >= best.weight:
                best = x
        return best.action if best is not None else None

    @property
    def motion_active(self) -> bool:
        return motion_active(self.motion)


@dataclass(frozen=True)
class Layer:
    """One layer the engine applies over the base mix."""

    name: str  # what the panel shows when the kernel cannot do it ("numpy (<name>)")
    stage: str  # where the reference path applies it (one of STAGES)
    active: Callable[[Frame], bool]
    kernel: bool  # whether the compiled kernel does it


LAYERS: tuple[Layer, ...] = (
    Layer("a masked or additive layer", "pose", lambda f: bool(f.layers), kernel=False),
    Layer("root motion / IK layers", "pose", lambda f: f.motion_active, kernel=False),
    Layer("shake", "local", lambda f: f.shake is not None, kernel=True),
    Layer("a triggered shake", "local", lambda f: bool(f.triggers), kernel=False),
    Layer("noise", "local", lambda f: f.noise is not None, kernel=False),
    Layer("springs", "world", lambda f: f.springs is not None, kernel=False),
    Layer("morph overrides", "morph", lambda f: bool(f.morph_overrides), kernel=True),
)


def kernel_lacks(frame: Frame, layers: tuple[Layer, ...] = LAYERS) -> str | None:
    """The name of the first layer on in ``frame`` that the compiled kernel does not do, else None."""
    for layer in layers:
        if not layer.kernel and layer.active(frame):
            return layer.name
    return None
