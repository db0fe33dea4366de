"""FBX animation stacks as clips: the worker's keys (the curves' own, plus those that make the
interpolation follow the curves between them, fbx_stacks) per node T / R / S as CUBICSPLINE channels
(the curves' slopes as the tangents), and blend weights as each morphed node's LINEAR weights
channel. A stack that animates nothing is skipped with a warning."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..anim.clip import Channel, MorphChannel, build_clip
from .reader_common import read_only, unique_names

KEY_BYTES = 160  # what one key costs the parent: its row, the channel's copy, the clip's packed track
CUBIC_KEY_BYTES = 2 * KEY_BYTES  # a cubic key carries its two slopes beside its value
MAX_ADDED_KEYS = 200_000  # about two seconds of ufbx evaluations in the worker, whatever the budget


def key_cap(budget) -> int:
    """How many keys the worker may add between the curves' own: what the load's budget leaves."""
    return max(0, min(MAX_ADDED_KEYS, (budget.limit - budget.used) // CUBIC_KEY_BYTES))


def read_clips(ctx, meshes, origin: list[int]) -> list:
    """The clips; ``origin``: the worker's mesh entry of each of ``meshes``."""
    kept = []  # (name, channels, morph) of the stacks that animate something
    for i, c in enumerate(ctx.meta.get("clips", [])):
        channels = []
        for path, name in (("t", "translation"), ("r", "rotation"), ("s", "scale")):
            cubic = ctx.has("cubic_" + path, i)
            for joint, times, values in _runs(ctx, i, path, f"animation {c['name']!r}", cubic=cubic):
                if cubic:  # rows (in slope, value, out slope): glTF CUBICSPLINE's (K, 3, D)
                    channels.append(Channel(joint, name, "CUBICSPLINE", times, values.reshape(len(times), 3, -1)))
                else:
                    channels.append(Channel(joint, name, "LINEAR", times, values))
        morph = _morph_channels(ctx, i, meshes, origin)
        if not channels and not morph:
            ctx.warnings.append(f"animation stack {c['name']!r} animates nothing; skipped")
            continue
        authored = read_only(ctx.array("key_times", i, finite=True)) if c.get("added_keys") else None
        kept.append((c["name"] or f"take{i}", channels, morph, authored))
    names = unique_names(k[0] for k in kept)  # repeated stack names: the later renamed, linearly
    # the file's keys stay the clip's keys (timeline ticks, stepping, its frame rate), not the added ones
    return [dataclasses.replace(build_clip(name, channels, morph), authored_times=authored)
            for name, (_, channels, morph, authored) in zip(names, kept, strict=True)]


def _runs(ctx, c: int, path: str, what: str, joints: bool = True, cubic: bool = False):
    """(target, times, values) per run of key rows of ``path`` in clip ``c``; targets as joints for T / R / S;
    ``cubic``: the cubic rows (values (in slope, value, out slope) flat)."""
    rows = ctx.array(("cubic_" if cubic else "keys_") + path, c, finite=True)
    targets = ctx.array("targets_" + path, c).astype(np.int64)
    counts = ctx.array("counts_" + path, c).astype(np.int64)
    if len(targets) != len(counts) or counts.sum() != len(rows) or np.any(counts < 0):
        ctx.fail(f"{what}: key arrays of different lengths")
    ctx.budget.charge(len(rows) * (CUBIC_KEY_BYTES if cubic else KEY_BYTES), f"{what}'s keys")
    starts = np.concatenate([[0], np.cumsum(counts)])
    out = []
    for t, a, b in zip(targets, starts[:-1], starts[1:], strict=True):
        if b == a:
            continue
        target = ctx.joint(int(t), what) if joints else int(t)
        out.append((target, *_strictly_increasing(rows[a:b, 0], rows[a:b, 1:])))
    return out


def _morph_channels(ctx, c: int, meshes, origin: list[int]) -> list[MorphChannel]:
    """Per mesh node with animated blend channels, one weights channel (K, W) over all its targets."""
    if not ctx.has("keys_w", c):
        return []
    keys = {e: (times, values[:, 0]) for e, times, values in _runs(ctx, c, "w", "blend shape weights", False)}
    out = []
    infos = ctx.meta.get("meshes", [])
    for mesh, k in zip(meshes, origin, strict=True):
        if not mesh.target_names:
            continue
        shapes = infos[k].get("blend_shapes", [])
        animated = [keys.get(s.get("element")) for s in shapes]
        if not any(a is not None for a in animated):
            continue
        times = np.unique(np.concatenate([a[0] for a in animated if a is not None]))
        # every target of the mesh on the union of the key times (linear, as the keys are)
        weights = np.stack([np.interp(times, *a) if a is not None else np.full(len(times), float(s["weight"]))
                            for a, s in zip(animated, shapes, strict=True)], axis=1)
        out.append(MorphChannel(mesh.node, "LINEAR", times, weights))
    return out


def _strictly_increasing(times: np.ndarray, values: np.ndarray):
    keep = np.concatenate([[True], np.diff(times) > 0])
    if not np.all(np.diff(times) >= 0):
        order = np.argsort(times, kind="stable")
        times, values = times[order], values[order]
        keep = np.concatenate([[True], np.diff(times) > 0])
    return times[keep], values[keep]
