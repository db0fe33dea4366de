"""Schedules of mixer actions for the usual requests: play, blend, "B after A", cross-fade, layers.

The command line (--blend, --then, --crossfade, --layer, --additive), the panel
and the Python API all build their AnimState.actions with these, so each
request means one thing everywhere. They return new lists and never mutate.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..anim.clip import Clip
from ..anim.mixer import ClipAction, weight_at
from ..model import Model
from .state import Action, EngineError


def clip_of(model: Model, key: str | None) -> Clip | None:
    """The clip for a name / index text; None (the first clip) or "none" (the rest pose)."""
    if key is None:
        return model.clips[0] if model.clips else None
    try:
        return model.clip(key)
    except KeyError as e:
        raise EngineError(e.args[0]) from None


def play(clip: str | None) -> list[Action]:
    """One clip whose time is the playback time; "none": the rest pose (no action at all)."""
    return [] if clip == "none" else [Action(clip)]


def base_actions(actions: list[Action]) -> list[Action]:
    return [a for a in actions if a.blend == "mix"]


def layer_actions(actions: list[Action]) -> list[Action]:
    return [a for a in actions if a.blend != "mix"]


def blend(actions: list[Action], clip: str, weight: float) -> list[Action]:
    """``clip`` at ``weight`` and the base so far at 1 - weight, all on the same time."""
    w = min(max(float(weight), 0.0), 1.0)
    base = [dataclasses.replace(a, weight=a.weight * (1.0 - w)) for a in base_actions(actions)]
    return base + [Action(clip, weight=w)] + layer_actions(actions)


def then(model: Model, first: str | None, second: str, transition: float) -> list[Action]:
    """``first`` once from time 0, then ``second`` from its first frame, the last ``transition``
    seconds of the one blending into the start of the other (clamped to both lengths)."""
    a, b = clip_of(model, first), clip_of(model, second)
    if a is None or b is None:
        raise EngineError("--then needs a clip to follow (the rest pose has no end)")
    len_a, len_b = a.duration - a.start, b.duration - b.start
    d = min(max(float(transition), 0.0), len_a, len_b)
    b_starts = len_a - d  # on the combined timeline, which lasts len_a + len_b - d
    return [Action(first, start=-a.start, loop="once", fade_out=(b_starts, d)),
            Action(second, start=b_starts - b.start, fade_in=(b_starts, d))]


def current(actions: list[Action], t: float) -> Action | None:
    """The base action weighing most at t (the later one on a tie)."""
    best, best_w = None, -1.0
    for a in base_actions(actions):
        w = weight_at(a.weight, a.fade_in, a.fade_out, t)
        if w > 0 and w >= best_w:
            best, best_w = a, w
    return best


def crossfade(model: Model, actions: list[Action], clip: str, at: float, duration: float,
              warp: bool = False) -> list[Action]:
    """Fade every base action out and ``clip`` in over [at, at + duration]; ``clip`` starts from its
    first frame at ``at`` or, with ``warp``, at the phase of what is playing (walk / run in step)."""
    b = clip_of(model, clip)
    d = max(float(duration), 0.0)
    leader = current(actions, at)
    out = []
    for a in base_actions(actions):
        if a.fade_out is not None and a.fade_out[0] + max(a.fade_out[1], 0.0) <= at:
            continue  # silent from `at` on: nothing left to fade
        if weight_at(a.weight, a.fade_in, None, at + d) <= 0:
            continue  # not started by the end of the fade
        fade_out = (at, d) if a.fade_out is None or a.fade_out[0] > at else a.fade_out
        out.append(dataclasses.replace(a, fade_out=fade_out))
    start = at - (b.start if b is not None else 0.0)
    sync = dataclasses.replace(leader, fade_in=None, fade_out=None) if warp and leader is not None else None
    out.append(Action(clip, start=start, fade_in=(at, d), sync=sync))
    return out + layer_actions(actions)


def override_layer(clip: str, subtree: str | None, weight: float = 1.0) -> Action:
    """``clip`` replacing the pose on ``subtree`` (all joints: None) at ``weight``; loops on its own."""
    return Action(clip, weight=weight, mask=subtree, blend="override", loop="loop")


def additive_layer(clip: str, weight: float = 1.0) -> Action:
    """``clip`` minus its first frame, added on top at ``weight``; loops on its own."""
    return Action(clip, weight=weight, blend="add", loop="loop")


def resolve(model: Model, a: Action, mode: str, mask: np.ndarray | None = None) -> ClipAction | None:
    """The mixer's action for plain ``a`` (None for the rest pose); ``mask``: its resolved mask."""
    clip = clip_of(model, a.clip)
    if clip is None:
        return None
    sync = resolve(model, a.sync, mode) if a.sync is not None else None
    return ClipAction(clip=clip, weight=a.weight, start=a.start, speed=a.speed, loop=a.loop or mode,
                       fade_in=a.fade_in, fade_out=a.fade_out, mask=mask, blend=a.blend, sync=sync)


def settle(model: Model, actions: list[Action], t: float, mode: str) -> list[Action]:
    """Keep only what plays at t, on its own: no fades, no phase lock, the same clip time at t."""
    a = current(actions, t)
    if a is None:
        return layer_actions(actions)
    m = resolve(model, a, mode)
    speed = a.speed or 1.0
    start = t - m.unwrapped_time(t) / speed
    plain = Action(a.clip, start=start, speed=a.speed, loop=a.loop)
    return [plain] + layer_actions(actions)
