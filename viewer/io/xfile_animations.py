"""DirectX .x AnimationSets as clips: every key type (quaternion, scale, position, matrix), times in ticks.

Rotation keys (w, x, y, z) become (x, y, -z, w): .x stores the conjugate of the frame's rotation
(D3DX convention); conjugating and mirroring Z leave only z negated. Matrix keys are decomposed,
with a warning when they carry shear.
"""

from __future__ import annotations

import numpy as np

from ..anim import quat
from ..anim.clip import Channel, build_clip
from ..anim.transform import compose, decompose
from .reader_common import first_far_matrix
from .xfile_frames import to_viewer_matrix
from .xfile_objects import XObject, XRef


def read_clip(ctx, k: int, aset: XObject):
    index = {n: i for i, n in enumerate(ctx.names)}
    name = aset.name or f"set{k}"
    channels = []
    for anim in aset.objects("Animation"):
        refs = [c.name for c in anim.children if isinstance(c, XRef)] + \
               [c.name for c in anim.children if isinstance(c, XObject) and c.type == "Frame" and c.name]
        if not refs:
            ctx.warn_once(f"anim:noref:{name}", f"an Animation in {name!r} names no frame; ignored")
            continue
        target = refs[0]
        if target not in index:
            ctx.warn_once(f"anim:{target}", f"animation of {target!r}: no such frame; ignored")
            continue
        joint = index[target]
        for key in anim.objects("AnimationKey"):
            channels += _keys(ctx, key, joint, f"AnimationKey of {target!r} in {name!r}")
        for child in anim.children:
            if isinstance(child, XObject) and child.type not in ("AnimationKey", "AnimationOptions", "Frame"):
                ctx.warn_once(f"anim:{child.type}", f"skipped unknown data object {child.type!r} in an animation")
    return build_clip(name, channels)


def _keys(ctx, key: XObject, joint: int, what: str) -> list[Channel]:
    n = key.nums
    if len(n) < 2:
        ctx.fail(f"{what} has no keys")
    ktype = n[0]
    width = {0: 4, 1: 3, 2: 3, 3: 16, 4: 16}.get(ktype)
    if width is None:
        ctx.fail(f"{what}: unknown key type {ktype:g}")
    count = ctx.count(n[1], f"{what} key count", (len(n) - 2) // (2 + width))
    block = n[2:2 + count * (2 + width)].reshape(count, 2 + width)
    if not np.all(block[:, 1] == width):
        ctx.fail(f"{what}: keys of type {ktype} must have {width} values")
    times = block[:, 0] / ctx.ticks
    values = block[:, 2:]
    keep = np.concatenate([[True], np.diff(times) > 0]) if count else np.zeros(0, bool)
    if count and not np.all(np.diff(times) >= 0):
        ctx.fail(f"{what}: key times go backwards")
    times, values = times[keep], values[keep]
    if not len(times):
        return []
    if ktype == 0:
        if not np.all(np.abs(values) <= 1e10):  # the norms would overflow (a RuntimeWarning)
            ctx.fail(f"{what}: a quaternion holds a value beyond 1e10")
        if np.any(np.linalg.norm(values, axis=1) < 1e-8):
            ctx.fail(f"{what}: a zero quaternion")
        q = np.stack([values[:, 1], values[:, 2], -values[:, 3], values[:, 0]], axis=1)  # see module doc
        return [Channel(joint, "rotation", "LINEAR", times, quat.normalize(q))]
    if ktype == 1:
        return [Channel(joint, "scale", "LINEAR", times, values)]
    if ktype == 2:
        return [Channel(joint, "translation", "LINEAR", times, values * np.array([1.0, 1.0, -1.0]))]
    mats = to_viewer_matrix(values)
    if (far := first_far_matrix(mats)) is not None:
        ctx.fail(f"{what}: matrix key {far} holds a value beyond 1e10 or not finite")
    t, r, s = decompose(mats)
    err = np.abs(compose(t, r, s) - mats).max()
    if err > 1e-4 * max(1.0, float(np.abs(mats).max())):
        ctx.warn_once(f"shear:{joint}", f"{what}: matrix keys carry shear; decomposed with error {err:.2g}")
    r = _continuous(r)
    return [Channel(joint, "translation", "LINEAR", times, t), Channel(joint, "rotation", "LINEAR", times, r),
            Channel(joint, "scale", "LINEAR", times, s)]


def _continuous(q: np.ndarray) -> np.ndarray:
    """Decomposed quaternions kept in one hemisphere key to key (slerp then takes the short way)."""
    if len(q) < 2:
        return q
    flips = np.sum(q[1:] * q[:-1], axis=1) < 0
    sign = np.concatenate([[1.0], np.cumprod(np.where(flips, -1.0, 1.0))])
    return q * sign[:, None]
