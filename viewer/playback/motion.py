"""Motion from another file on the current character: the source's clip retargeted (anim/retarget.py)
onto the model's skeleton and added to its clips, so the mixer plays it like any other clip
(blending, layers, the shake, IK all apply).

A bone map file (JSON) overrides the automatic map: ``{"target joint": "source joint" | null}``
(null leaves the target joint at rest).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..anim.clip import Clip
from ..anim.retarget import retarget
from ..model import Model
from .bone_map import BoneMap, build_map
from .state import EngineError


def skin_keep(model: Model) -> np.ndarray | None:
    """The joints a humanoid is looked for among: the skins' joints and their ancestors (all joints
    of a bare skeleton such as a BVH)."""
    skel = model.skeleton
    if not model.skins:
        return None
    keep = np.zeros(skel.joint_count, bool)
    for skin in model.skins:
        for j in skin.joints:
            j = int(j)
            while j >= 0 and not keep[j]:
                keep[j] = True
                j = int(skel.parents[j])
    return keep


def read_overrides(path: str | Path | None) -> dict[str, str | None] | None:
    """A bone map file: one JSON object of target joint name -> source joint name (or null)."""
    if path is None:
        return None
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise EngineError(f"bone map {path.name}: no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise EngineError(f"bone map {path.name}: not readable JSON ({e})") from None
    if not isinstance(data, dict) or not all(isinstance(k, str) and (v is None or isinstance(v, str))
                                             for k, v in data.items()):
        raise EngineError(f"bone map {path.name}: expected an object of target joint -> source joint or null")
    return data


def bone_map_for(source: Model, target: Model, overrides: dict | None = None) -> BoneMap:
    try:
        bm = build_map(source.skeleton, target.skeleton, skin_keep(source), skin_keep(target), overrides)
    except KeyError as e:
        raise EngineError(e.args[0]) from None
    for which, h in (("source", bm.source), ("target", bm.target)):
        if h.problems:
            raise EngineError(f"{which} {getattr(source if which == 'source' else target, 'path', '')}: "
                              f"no humanoid found ({h.problems[0]})")
    return bm


def motion_name(source: Model, clip: Clip, taken=()) -> str:
    """The retargeted clip's name: the source's file stem / its clip, or the clip's name alone where
    that is the stem (a BVH's one take: "01_01", not "01_01/01_01") and no name in ``taken``."""
    stem = Path(source.path).stem
    return stem if clip.name == stem and stem not in taken else f"{stem}/{clip.name}"


def add_motion(target: Model, source: Model, clip_key: str | None = None,
               overrides: dict | None = None) -> tuple[Clip, BoneMap]:
    """Retarget ``source``'s clip (default: its first) onto ``target`` and add it to target.clips
    (replacing a clip of the same name); the clip and the map used."""
    try:
        clip = source.clip(clip_key) if clip_key is not None else (source.clips[0] if source.clips else None)
    except KeyError as e:
        raise EngineError(e.args[0]) from None
    if clip is None:
        raise EngineError(f"{Path(source.path).name} has no clip to play")
    bm = bone_map_for(source, target, overrides)
    retargeted = target.source.setdefault("retargeted", set())  # names add_motion gave: replaced, not clashes
    own = {c.name for c in target.clips} - retargeted
    baked = retarget(source.skeleton, clip, target.skeleton, bm, name=motion_name(source, clip, own))
    target.clips[:] = [c for c in target.clips if c.name != baked.name] + [baked]
    retargeted.add(baked.name)
    target.source.setdefault("bone_maps", {})[baked.name] = (source, bm)
    # how to make it again (the window's session): the file, its clip, the overrides asked for
    target.source.setdefault("motion_specs", {})[baked.name] = {
        "name": baked.name, "path": str(Path(source.path).resolve()), "clip": clip.name,
        "overrides": dict(overrides or {}), "offset": 0.0, "snap": False}
    return baked, bm
