"""Skeleton checks: duplicate names, several roots, zero-length bones, units, a figure lying down."""

from __future__ import annotations

import re
from collections import Counter

import numpy as np

from .records import Finding

# unique_names' suffix (".2", ".3", ...): not Blender's ".001", which is a distinct name in the file
_RENAMED = re.compile(r"^(.*)\.([2-9]|[1-9]\d+)$")
_S = float(np.sqrt(0.5))
TURNS = {"+Z": np.array([-_S, 0, 0, _S]), "-Z": np.array([_S, 0, 0, _S]),  # each turns its axis to +Y
         "+X": np.array([0, 0, _S, _S]), "-X": np.array([0, 0, -_S, _S]), "-Y": np.array([1.0, 0, 0, 0])}
MIN_HEIGHT, MAX_HEIGHT = 0.05, 50.0  # metres: outside this a character is almost surely in the wrong unit


def check_skeleton(model, facts) -> list[Finding]:
    """``facts``: the asset's shared measures (audit.facts.Facts)."""
    names = model.skeleton.names
    if model.skins:  # a mesh node named like its bone (Blender's habit) is harmless: only joints count
        names = [names[j] for j in facts.joints]
    out = _duplicates(names) + _roots(model) + _zero_bones(model, facts)
    height = facts.height
    if height > 0 and not (MIN_HEIGHT <= height <= MAX_HEIGHT):
        guess = "centimetres" if height > MAX_HEIGHT else "kilometres or a scale of 0.01"
        meant = height / 100 if height > MAX_HEIGHT else height * 100
        out.append(Finding.of("skeleton.units", f"the figure is {height:,.4g} m tall as read; authored in {guess} "
                              f"it would be {meant:.3g} m (re-export in metres, or scale it)"))
    lying = _lying_axis(model, facts)
    if lying:
        out.append(Finding.of("skeleton.lying-down", f"the figure stands along {lying}, not Y (up: "
                              f"{model.source.get('up', 'Y')}); --up or the exporter's up axis fixes it"))
    return out


def _spine_angle(rest, humanoid) -> float | None:
    """Degrees between +Y and the hips-to-head direction of a humanoid (None without both)."""
    if humanoid is None or "hips" not in humanoid.joints or "head" not in humanoid.joints:
        return None
    spine = rest[humanoid.joints["head"], :3, 3] - rest[humanoid.joints["hips"], :3, 3]
    return float(np.degrees(np.arccos(np.clip(spine[1] / max(np.linalg.norm(spine), 1e-12), -1, 1))))


def _lying_axis(model, facts) -> str | None:
    """The axis a skinned figure stands along when that is not +Y: its humanoid spine, or, where it
    maps as a humanoid only once turned (the mapping reads heights along Y), the turn that maps it."""
    from ..anim.retarget import rest_world
    from ..io.up_axis import turn_skeleton
    from ..playback.bone_map import analyse

    if facts.keep is None:
        return None
    angle = _spine_angle(facts.rest, facts.humanoid)
    if angle is not None:
        return None if angle <= 45.0 else "another axis"
    roots = np.flatnonzero(model.skeleton.parents < 0)
    for axis, q in TURNS.items():
        turned = turn_skeleton(model.skeleton, roots, q)
        h = analyse(turned, facts.keep)
        angle = None if h.problems else _spine_angle(rest_world(turned), h)
        if angle is not None and angle <= 30.0:
            return axis
    return None


def _duplicates(names) -> list[Finding]:
    counts = Counter(names)
    taken = set(names)
    dup = sorted({n for n, c in counts.items() if c > 1})
    dup += sorted({m.group(1) for n in names if (m := _RENAMED.match(n)) and m.group(1) in taken} - set(dup))
    if not dup:
        return []
    shown = ", ".join(repr(n) for n in dup[:8]) + (f" and {len(dup) - 8} more" if len(dup) > 8 else "")
    return [Finding.of("skeleton.duplicate-names", f"{len(dup)} names used by several joints: {shown}",
                       joint=dup[0])]


def _roots(model) -> list[Finding]:
    parents = model.skeleton.parents
    out = []
    for skin in model.skins:
        inside = set(int(j) for j in skin.joints)
        roots = []
        for j in skin.joints:  # a root: no ancestor of it is a joint of the same skin
            p = int(parents[j])
            while p >= 0 and p not in inside:
                p = int(parents[p])
            if p < 0:
                roots.append(int(j))
        if len(roots) > 1:
            names = ", ".join(repr(model.skeleton.names[j]) for j in roots[:6])
            out.append(Finding.of("skeleton.roots", f"skin {skin.name!r} has {len(roots)} roots: {names}"))
    return out


def _zero_bones(model, facts) -> list[Finding]:
    """Skin joints at their (skin-joint) parent's position, within 1e-5 of the figure's height."""
    if not model.skins or facts.height <= 0:
        return []
    joints = facts.joints
    parents = model.skeleton.parents[joints]
    has = np.isin(parents, joints)
    pos = facts.rest[:, :3, 3]
    gap = np.linalg.norm(pos[joints[has]] - pos[parents[has]], axis=-1)
    zero = joints[has][gap < 1e-5 * facts.height]
    if not len(zero):
        return []
    names = [model.skeleton.names[j] for j in zero]
    return [Finding.of("skeleton.zero-bone", f"{len(zero)} joints sit on their parent: "
                       + ", ".join(map(repr, names[:6])) + ("..." if len(names) > 6 else ""), joint=names[0])]
