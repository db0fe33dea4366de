"""Which way is up: turning a Z-up or X-up model into the runtime's Y-up, after any reader.

``--up y|z|x`` names the file's up axis; ``auto`` takes the reader's word where the format has
one (glTF is Y-up by its spec; FBX readers convert with the file's own axis system and report
``up_axis`` "y"), and otherwise guesses from the rest pose: a standing figure is taller than it
is deep, so Z is up when the rest extent along Z clearly exceeds that along Y.

The rotation is folded into the root joints (rest transform and their animation keys), so joint
count, names and skins are unchanged: a root's local T R S becomes (Q T) (Q R) S, exactly, and a
skinned mesh follows its joints (its bind-space vertices are untouched).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..anim import quat
from ..anim.clip import Clip, Track
from ..anim.skeleton import Skeleton

CHOICES = ("auto", "y", "z", "x")
# The rotation taking each up axis to +Y (right-handed): quaternions x y z w.
_S = np.sqrt(0.5)
TO_Y_UP = {"y": np.array([0.0, 0.0, 0.0, 1.0]),
           "z": np.array([-_S, 0.0, 0.0, _S]),  # -90 deg about X: +Z -> +Y
           "-z": np.array([_S, 0.0, 0.0, _S]),  # +90 deg about X: -Z -> +Y (auto only)
           "x": np.array([0.0, 0.0, _S, _S])}  # +90 deg about Z: +X -> +Y
TALLER = 1.5  # Z must exceed Y by this factor for auto to call a model Z-up


def guess_up(model) -> tuple[str, str]:
    """(axis, why) for ``auto``."""
    declared = model.source.get("up_axis")
    if declared in TO_Y_UP:
        shown = model.source.get("declared_up", declared.upper())
        return declared, f"the file declares {shown} up" + (", converted by the reader" if shown != "+Y" else "")
    if model.format in ("gltf", "glb"):
        return "y", "glTF is Y up"
    pts = rest_points(model)
    if len(pts) < 2:
        return "y", "nothing to measure"
    lo, hi = pts.min(0), pts.max(0)
    ext = hi - lo
    if ext[2] > TALLER * ext[1]:
        # Which end is the head: a figure has more of itself (vertices, or joints) above its middle.
        head_low = np.median(pts[:, 2]) < (lo[2] + hi[2]) / 2
        axis = "-z" if head_low else "z"
        return axis, (f"the first pose is {ext[2] / max(ext[1], 1e-12):.2g} times taller along Z than along Y, "
                      f"its bulk toward {'-' if head_low else '+'}Z")
    return "y", "the first pose stands along Y"


def rest_points(model, limit: int = 4000) -> np.ndarray:
    """Drawn vertices (subsampled; morphed, then skinned), or the joints when there is no mesh, in the pose first shown:
    the first clip's first frame where there is one (animation keys often override the rest
    transforms of the roots, as in tiny.x), else the rest pose."""
    from ..anim.deform import Deformer
    from ..anim.pose import evaluate

    clip = model.clips[0] if model.clips else None
    pose = evaluate(model.skeleton, model.skins, clip, [clip.start if clip else 0.0])
    parts = [np.asarray(p[0], np.float64) for _, _, p in Deformer(model, pose).drawn(limit)]
    if not parts:
        parts = [pose.world[0, :, :3, 3]]
    return np.concatenate(parts)


def apply_up(model, up: str = "auto"):
    """The model turned so that its up axis is +Y (the same model when it already is)."""
    if up not in CHOICES:
        raise ValueError(f"--up {up!r}: expected one of {', '.join(CHOICES)}")
    axis, why = guess_up(model) if up == "auto" else (up, "--up")
    model.source["up"] = f"{axis.upper()} ({why})"
    if axis == "y":
        return model
    q = TO_Y_UP[axis]
    roots = np.flatnonzero(model.skeleton.parents < 0)
    model.skeleton = turn_skeleton(model.skeleton, roots, q)
    model.clips = [_turn_clip(c, roots, q) for c in model.clips]
    model.source["up_axis"] = "y"
    return model


def turn_skeleton(skel: Skeleton, roots: np.ndarray, q: np.ndarray) -> Skeleton:
    t = skel.rest_translation.copy()
    r = skel.rest_rotation.copy()
    t[roots] = quat.rotate(q, t[roots])
    r[roots] = quat.multiply(q, r[roots])
    fixed = skel.fixed_local_matrix.copy()
    m = np.eye(4)
    m[:3, :3] = quat.to_matrix(q)
    at_root = np.isin(skel.fixed_local_index, roots)
    fixed[at_root] = m @ fixed[at_root]
    return Skeleton(names=skel.names, parents=skel.parents, rest_translation=t, rest_rotation=r,
                    rest_scale=skel.rest_scale, fixed_local_index=skel.fixed_local_index,
                    fixed_local_matrix=fixed, source_index=skel.source_index)


def _turn_clip(clip: Clip, roots: np.ndarray, q: np.ndarray) -> Clip:
    tracks = []
    for tr in clip.tracks:
        if tr.path == "scale" or not np.isin(tr.targets, roots).any():
            tracks.append(tr)
            continue
        values = tr.values.copy()
        counts = np.diff(tr.offsets)
        rows = np.repeat(np.isin(tr.targets, roots), counts)  # keys of root channels
        # Both maps are linear, so cubic tangents (axis 1 of (M, 3, D)) turn the same way.
        if tr.path == "translation":
            values[rows] = quat.rotate(q, values[rows])
        else:
            values[rows] = quat.multiply(q, values[rows])
        tracks.append(Track(path=tr.path, interpolation=tr.interpolation, targets=tr.targets,
                            offsets=tr.offsets, times=tr.times, values=_ro(values)))
    return dataclasses.replace(clip, tracks=tuple(tracks))


def _ro(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a
