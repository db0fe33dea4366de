"""The retarget workspace's edits (ui.retarget_workspace): a motion retargeted again with the bone map
as the user edited it, its hips raised or lowered (a height offset, or snapped so that the lowest
joint over the clip touches the floor), and the map written back as the JSON `--bone-map` reads."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from ..anim.clip import Track
from ..anim.pose import evaluate
from ..anim.retarget import bake_times, rest_world
from .motion import add_motion, motion_name


def map_as_overrides(bm, source, target) -> dict[str, str | None]:
    """The whole map as `--bone-map` overrides: every mapped target joint -> its source joint, and
    null for the target's humanoid joints left at rest."""
    sn, tn = source.skeleton.names, target.skeleton.names
    out: dict[str, str | None] = {tn[t]: None for t in bm.target.joints.values()}
    out.update({tn[t]: sn[s] for t, s in bm.pairs.items()})
    return dict(sorted(out.items()))


def save_map(path: str | Path, overrides: dict[str, str | None]) -> Path:
    """Write the map (OSError where it cannot); read back by playback.motion.read_overrides."""
    path = Path(path).expanduser().resolve()
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(overrides, indent=1, sort_keys=True) + "\n")
    return path


def source_clip(source, name: str):
    """The clip of ``source`` a retargeted clip called ``name`` came from."""
    stem = Path(source.path).stem
    return next(c for c in source.clips if name in (f"{stem}/{c.name}", motion_name(source, c)))


def retarget_again(target, name: str, edits: dict, offset: float = 0.0, snap: bool = False):
    """Retarget the motion ``name`` (on ``target``) again with the user's ``edits`` over the overrides
    it was made with (a --bone-map file's, earlier edits), then move its hips up by ``offset`` metres
    (after snapping the clip's lowest joint to the floor, with ``snap``). Replaces the clip in
    target.clips, the map in target.source["bone_maps"] and the recipe in ["motion_specs"] (what the
    window's session keeps); returns (clip, map)."""
    source, _ = target.source["bone_maps"][name]
    spec = target.source.get("motion_specs", {}).get(name, {})
    overrides = {**spec.get("overrides", {}), **edits}
    baked, bm = add_motion(target, source, source_clip(source, name).name, overrides)
    lift = offset - (lowest(target, baked, bm) if snap else 0.0)
    if lift:
        baked = raise_hips(target, baked, bm, lift)
        target.clips[:] = [c for c in target.clips if c.name != baked.name] + [baked]
    target.source["bone_maps"][baked.name] = (source, bm)
    target.source["motion_specs"][baked.name].update(offset=float(offset), snap=bool(snap))
    return baked, bm


def motion_specs(target) -> list[dict]:
    """How to make each retargeted motion on ``target`` again (JSON): its file, clip, overrides, hip
    offset and snap; the window's session keeps them and ``replay`` restores them."""
    names = {c.name for c in target.clips}
    return [dict(spec) for name, spec in target.source.get("motion_specs", {}).items() if name in names]


def replay(target, source, spec: dict) -> str:
    """Retarget ``source`` (the file spec["path"] names, loaded) onto ``target`` as ``spec`` says;
    the clip's name. EngineError / KeyError / StopIteration where it no longer fits."""
    baked, _ = add_motion(target, source, spec["clip"], dict(spec.get("overrides") or {}))
    offset, snap = float(spec.get("offset", 0.0)), bool(spec.get("snap", False))
    if offset or snap:
        baked, _ = retarget_again(target, baked.name, {}, offset, snap)
    return baked.name


def lowest(model, clip, bm) -> float:
    """The lowest the figure's soles (the leg chains' ends; else every joint below the hips) come over
    the clip (world Y)."""
    skel = model.skeleton
    joints = list(bm.target.soles)
    hips = bm.target.joints.get("hips")
    if not joints and hips is not None:
        joints = [j for j in range(skel.joint_count) if _below(skel.parents, j, hips)]
    times = bake_times(clip)  # every frame at the clip's rate: 60 samples over 23 s missed the lowest steps
    world = evaluate(skel, [], clip, times).world
    return float(world[:, joints or slice(None), 1, 3].min())


def _below(parents, j: int, top: int) -> bool:
    while j >= 0:
        if j == top:
            return True
        j = int(parents[j])
    return False


def raise_hips(model, clip, bm, dy: float):
    """``clip`` with the hips' translation keys moved ``dy`` up in the world (in the hips' parent's
    frame at rest, which the retargeted clip does not animate)."""
    hips = bm.target.joints.get("hips")
    parent = int(model.skeleton.parents[hips]) if hips is not None else -1
    linear = rest_world(model.skeleton)[parent, :3, :3] if parent >= 0 else np.eye(3)
    delta = np.linalg.solve(linear, np.array([0.0, dy, 0.0]))
    tracks = []
    for tr in clip.tracks:
        k = np.flatnonzero(tr.targets == hips) if tr.path == "translation" else []
        if len(k):
            values = np.array(tr.values)
            values[tr.offsets[k[0]]:tr.offsets[k[0] + 1]] += delta
            tr = Track(tr.path, tr.interpolation, tr.targets, tr.offsets, tr.times, values)
        tracks.append(tr)
    return dataclasses.replace(clip, tracks=tuple(tracks))
