"""The one plain state object of the animation engine, shared by the CLI, the tests and the UI.

Everything a user can tune lives here as plain data (numbers, strings, small
lists), so it can be edited by a slider, set from `--shake-set speed=30`,
saved as JSON and compared in a test.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

from ..anim.masks import resolve_joint


class EngineError(ValueError):
    """A state that does not fit the model (an unknown clip or joint); one line."""


@dataclass
class ShakeParams:
    """The paper's shake: factor = cos(t * speed) * amplitude, per-bone modifiers, fade."""

    speed: float = 40.0
    amplitude: float = 0.3
    attenuation: float = 0.3
    trans: tuple[float, float, float] = (0.0, 1.0, 0.0)
    rot: tuple[float, float, float] = (0.0, 0.1, 0.0)  # radians
    fade: float = 0.0  # 0: full effect, 1: none
    type: str = "custom"  # the preset it came from
    bone: str | None = None  # subtree root; None: the whole skeleton


@dataclass
class Trigger:
    """An event-triggered shake: fades in, holds and fades out through ``fade``."""

    preset: str
    start: float
    strength: float = 1.0
    duration: float = 0.8
    shake: ShakeParams | None = None  # the shake it fires when not a preset's (a copy of a tuned one)

    def params(self) -> ShakeParams:
        """The shake this trigger fires (a fresh copy: the caller may scale it)."""
        from dataclasses import replace

        return replace(self.shake) if self.shake is not None else shake_from_preset(self.preset)


@dataclass
class NoiseParams:
    enabled: bool = False
    amplitude: float = 0.05  # radians at modifier 1
    frequency: float = 1.5  # Hz, centre of the band
    attenuation: float = 0.0  # the shake's rule, per level below ``bone``
    seed: int = 0
    bone: str | None = None


@dataclass
class SpringSettings:
    enabled: bool = False
    chain: str | None = None  # the chain's root joint (e.g. ponytail_01)
    stiffness: float = 120.0
    damping: float = 8.0
    gravity: float = 0.0


@dataclass
class Action:
    """A clip in the mixer, as plain data (names, not objects): what the panel edits and JSON saves.

    viewer.anim.mixer defines what each field means; the Engine resolves the names.
    """

    clip: str | None = None  # name, index as text, or None for the model's first clip
    weight: float = 1.0
    start: float = 0.0  # the playback time at which the clip's time 0 plays
    speed: float = 1.0
    loop: str | None = None  # loop | once | pingpong; None: the state's mode
    fade_in: tuple[float, float] | None = None  # (start, duration): the weight ramps up from 0
    fade_out: tuple[float, float] | None = None  # (start, duration): the weight ramps down to 0
    mask: str | None = None  # subtree spec "Spine" or "Spine:1,LeftArm:0.5"; None: all joints
    blend: str = "mix"  # mix (the base pose) | override | add
    sync: Action | None = None  # phase-locked to this action during the fade-in (warp)


def _first_clip() -> list[Action]:
    return [Action()]


@dataclass
class MotionSettings:
    """Root motion, IK and look-at layers (playback/motion_layers.py), after blending, before the shake."""

    root_motion: str = "clip"  # clip (as keyed) | in-place (horizontal motion removed) | world (accumulated)
    foot_lock: float = 0.0  # weight of foot locking from the clip's detected contacts (0: off)
    look_at: tuple[float, float, float] | None = None  # a world point the head (and eyes) aim at
    look_weight: float = 1.0
    follow: bool = False  # the camera follows the hips (window, render-anim)


ROOT_MOTIONS = ("clip", "in-place", "world")


@dataclass
class AnimState:
    time: float = 0.0  # the playback time in seconds; the clock (controller.Clock) moves it
    interp: str = "auto"  # auto | nearest | linear | cubic
    speed: float = 1.0
    mode: str = "loop"  # loop | once | pingpong
    playing: bool = True
    actions: list[Action] = field(default_factory=_first_clip)  # none: the rest pose
    shake_enabled: bool = False
    shake: ShakeParams = field(default_factory=ShakeParams)
    triggers: list[Trigger] = field(default_factory=list)
    noise: NoiseParams = field(default_factory=NoiseParams)
    spring: SpringSettings = field(default_factory=SpringSettings)
    # Morph weights set by hand (the panel's sliders): flat slot (skeleton.morph) -> weight,
    # replacing what the clips and the mesh's defaults give.
    morph_overrides: dict[int, float] = field(default_factory=dict)
    motion: MotionSettings = field(default_factory=MotionSettings)
    # The animation graph (playback/graph.py's JSON document: blend spaces, state machines) and its
    # parameters' values over the graph's defaults (a number, or keys [[t, v], ...]). With a graph,
    # it makes the base pose; ``actions`` then adds only their override / add layers.
    graph: dict | None = None
    params: dict = field(default_factory=dict)


# -- shake presets -------------------------------------------------------------------------

# Bones are lists of candidate names, tried in order against the model's joints.
PRESETS: dict[str, dict] = {
    "arm-shake": dict(speed=40.0, amplitude=0.3, attenuation=0.3, trans=(0.0, 1.0, 0.0),
                      rot=(0.0, 0.1, 0.0),
                      bone=["chest", "spine_02", "Spine2", "Spine1", "Chest", "torso_joint_3",
                            "mixamorig:Spine2"]),
    "shiver": dict(speed=75.0, amplitude=0.12, attenuation=0.05, trans=(0.4, 0.3, 0.2),
                   rot=(0.04, 0.03, 0.06), bone=None),
    "head-bob": dict(speed=9.0, amplitude=0.6, attenuation=0.0, trans=(0.0, 0.4, 0.0),
                     rot=(0.18, 0.0, 0.0), bone=["neck", "Neck", "head", "Head", "neck_joint_1",
                                                  "mixamorig:Neck"]),
    "hit-react": dict(speed=22.0, amplitude=0.9, attenuation=-0.15, trans=(0.0, 0.0, -1.5),
                      rot=(0.22, 0.0, 0.06), bone=["spine_01", "Spine", "spine", "torso_joint_1",
                                                    "mixamorig:Spine"]),
}


def preset_names() -> list[str]:
    return sorted(PRESETS)


def shake_from_preset(name: str, skeleton=None) -> ShakeParams:
    """The preset's parameters; its bone the first candidate name, or with ``skeleton`` the joint
    that candidate names there (``bind_preset_bone``)."""
    if name not in PRESETS:
        raise KeyError(f"unknown shake preset {name!r} (presets: {', '.join(preset_names())})")
    p = dict(PRESETS[name])
    bone = p.pop("bone")
    params = ShakeParams(**p, type=name)
    params.bone = bone[0] if isinstance(bone, list) else bone
    return params if skeleton is None else bind_preset_bone(params, skeleton)


def bind_preset_bone(params: ShakeParams, skeleton) -> ShakeParams:
    """A preset's bone as ``skeleton`` names it: the first of the preset's candidates it has, as the
    engine resolves them, so the panel shows and the session keeps the joint that shakes (it showed
    "(whole skeleton)" over a stored "neck" on mixamorig:Neck). Only the unbound first candidate or
    a bone this skeleton lacks (the last model's) is replaced: a bone the user picked stays."""
    candidates = preset_bone_candidates(params.type) if params.type in PRESETS else None
    if not candidates or (params.bone != candidates[0] and _joint(skeleton, params.bone) is not None):
        return params
    for name in candidates:
        j = _joint(skeleton, name)
        if j is not None:
            return replace(params, bone=skeleton.names[j])
    return replace(params, bone=candidates[0])  # none here: the engine warns, shakes the whole skeleton


def _joint(skeleton, name: str | None) -> int | None:
    if name is None:
        return -1  # the whole skeleton, chosen
    try:
        return resolve_joint(skeleton, name)
    except KeyError:
        return None


def preset_bone_candidates(name: str) -> list[str] | None:
    bone = PRESETS.get(name, {}).get("bone")
    return bone if isinstance(bone, list) or bone is None else [bone]


SHAKE_KEYS = {f.name for f in fields(ShakeParams)}


def shake_from_dict(data: dict, source: str = "shake") -> ShakeParams:
    unknown = set(data) - SHAKE_KEYS
    if unknown:
        raise ValueError(f"{source}: unknown shake parameter(s) {', '.join(sorted(unknown))} "
                         f"(known: {', '.join(sorted(SHAKE_KEYS))})")
    params = ShakeParams()
    for key, value in data.items():
        set_shake_param(params, key, value, source)
    return params


def set_shake_param(params: ShakeParams, key: str, value: object, source: str = "shake") -> None:
    """Set one parameter from a JSON value or a CLI string (vectors as 'x,y,z')."""
    if key not in SHAKE_KEYS:
        known = ", ".join(sorted(SHAKE_KEYS))
        raise ValueError(f"{source}: unknown shake parameter {key!r} (known: {known})")
    try:
        if key in ("trans", "rot"):
            vals = [float(v) for v in value.split(",")] if isinstance(value, str) else list(map(float, value))
            if len(vals) != 3:
                raise ValueError
            value = tuple(vals)
        elif key in ("type",):
            value = str(value)
        elif key == "bone":
            value = None if value in (None, "", "none", "None") else str(value)
        else:
            value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{source}: {key}={value!r} is not a valid value") from None
    if key == "fade" and not 0.0 <= value <= 1.0:
        raise ValueError(f"{source}: fade must be between 0 and 1")
    setattr(params, key, value)


def save_shake(params: ShakeParams, path: str | Path) -> None:
    """Write a shake preset as JSON atomically (a temp file renamed over the target)."""
    path = Path(path)
    data = json.dumps(asdict(params), indent=2)
    fd, tmp = tempfile.mkstemp(dir=path.parent or ".", prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(data + "\n")
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def read_json(path: Path, shown: str):
    """A JSON file's data; ValueError "SHOWN: problem" (missing, unreadable, the line of bad JSON)."""
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"{shown}: no such file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ValueError(f"{shown}: cannot read ({e})") from None
    except json.JSONDecodeError as e:
        raise ValueError(f"{shown}: invalid JSON at line {e.lineno} column {e.colno}: {e.msg}") from None


def load_shake(path: str | Path) -> ShakeParams:
    """A shake preset from JSON; ValueError with one clear line when it is unusable."""
    path = Path(path)
    data = read_json(path, path.name)
    if not isinstance(data, dict):
        raise ValueError(f"{path.name}: a shake preset must be a JSON object")
    return shake_from_dict(data, path.name)
