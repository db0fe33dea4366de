"""glTF animations as clips: channels by path, samplers checked (CUBICSPLINE holds in, value, out)."""

from __future__ import annotations

import numpy as np

from ..anim.clip import Channel, Clip, MorphChannel, build_clip
from .reader_common import unique_names

INTERPOLATIONS = ("STEP", "LINEAR", "CUBICSPLINE")


def read_clips(ctx, morph) -> list[Clip]:
    """The animations; ``morph`` (the skeleton's MorphLayout) checks each weights channel's width."""
    animations = ctx.g.animations or []
    names = unique_names(anim.name or f"animation{ai}" for ai, anim in enumerate(animations))
    clips = []
    for ai, anim in enumerate(animations):
        name = names[ai]
        channels, morph_channels = [], []
        samplers = anim.samplers or []
        for ci, ch in enumerate(anim.channels or []):
            what = f"animation {ai} channel {ci}"
            target = ch.target
            if target is None or target.node is None:
                continue  # allowed by the spec (an extension may define the target)
            if not isinstance(target.node, int) or not 0 <= target.node < len(ctx.nodes):
                ctx.fail(f"{what} targets node {target.node!r}, which does not exist")
            if not isinstance(ch.sampler, int) or not 0 <= ch.sampler < len(samplers):
                ctx.fail(f"{what} uses sampler {ch.sampler!r}, which does not exist")
            path = target.path
            if path not in ("translation", "rotation", "scale", "weights"):
                ctx.warnings.append(f"{what} animates unknown path {path!r}; ignored")
                continue
            sampler = samplers[ch.sampler]
            interp = sampler.interpolation or "LINEAR"
            if interp not in INTERPOLATIONS:
                ctx.fail(f"{what}: unknown interpolation {interp!r}")
            times, values = _sampler_data(ctx, sampler, f"{what} sampler {ch.sampler}", interp,
                                               path)
            joint = int(ctx.joint_of[target.node])
            if path == "weights":
                if values.shape[-1] != morph.count[joint]:
                    ctx.warnings.append(f"{what} animates {values.shape[-1]} morph weights of node "
                                        f"{target.node}, which has {int(morph.count[joint])} targets; ignored")
                    continue
                morph_channels.append(MorphChannel(joint, interp, times, values))
            else:
                channels.append(Channel(joint, path, interp, times, values))
        clips.append(build_clip(name, channels, morph_channels))
    return clips


def _sampler_data(ctx, sampler, what: str, interp: str, path: str):
    times = ctx.acc.read(sampler.input, what=f"{what} input")
    if times.shape[1:] != (1,) or times.dtype.kind != "f":
        ctx.fail(f"{what}: input must be SCALAR floats")
    times = times[:, 0].astype(np.float64)
    if len(times) > 1 and np.any(np.diff(times) <= 0):
        k = int(np.argmax(np.diff(times) <= 0)) + 1
        ctx.fail(f"{what}: input times are not strictly increasing (key {k})")
    out = ctx.acc.read(sampler.output, as_float=True, what=f"{what} output")
    out = out.reshape(len(out), -1).astype(np.float64)
    k = len(times)
    per_key = 3 if interp == "CUBICSPLINE" else 1
    if path == "weights":
        if out.size % (k * per_key):
            ctx.fail(f"{what}: {out.size} weight outputs for {k} keys")
        values = out.reshape(k, per_key, -1) if per_key == 3 else out.reshape(k, -1)
        return times, values
    width = {"translation": 3, "rotation": 4, "scale": 3}[path]
    if out.shape[1] != width:
        ctx.fail(f"{what}: {path} output has {out.shape[1]} components, expected {width}")
    if len(out) != k * per_key:
        ctx.fail(f"{what}: {len(out)} outputs for {k} keys of {interp} (expected {k * per_key})")
    if per_key == 3:
        values = out.reshape(k, 3, width)
    else:
        values = out
        if path == "rotation":
            norms = np.linalg.norm(values, axis=1)
            if np.any(norms < 1e-8):
                ctx.fail(f"{what}: rotation key {int(np.argmax(norms < 1e-8))} is a zero quaternion")
    return times, values
