"""Checks of a clip's raw keys: duration, order, finiteness, unit and hemisphere of rotations, scale."""

from __future__ import annotations

import numpy as np

from .records import Finding


def check_keys(model, clip) -> list[Finding]:
    out = []
    keyed = [len(t.times) for t in clip.tracks] + [len(m.times) for m in clip.morph_channels]
    if sum(keyed) and clip.duration <= clip.start:
        out.append(Finding.of("clip.duration", f"lasts {clip.duration - clip.start:g} s: every key is at "
                              f"t = {clip.start:g} s, so it plays as a still pose", clip=clip.name))
    if clip.off_unit_rotations:  # counted as the clip was built: the keys are unit by now
        out.append(Finding.of("clip.quat-norm", f"{clip.off_unit_rotations} rotation keys were not unit "
                              "quaternions (renormalised on load)", clip=clip.name))
    names = model.skeleton.names
    # NaN keys and keys out of order never get this far: the readers refuse them (io.model_checks,
    # the glTF reader), and classify turns those refusals into clip.nan / clip.keys-order.
    for track in clip.tracks:
        values = track.values[:, 1] if track.values.ndim == 3 else track.values  # cubic: the key values
        if track.path == "rotation":
            out += _flips(clip, track, values, names)
        elif track.path == "scale":
            out += _scales(clip, track, values, model.skeleton.rest_scale, names)
    return out


def _flips(clip, track, values, names) -> list[Finding]:
    out, flips = [], []
    for c, (a, b) in enumerate(zip(track.offsets[:-1], track.offsets[1:], strict=True)):
        if b - a > 1 and track.interpolation != "STEP":
            dots = np.sum(values[a:b - 1] * values[a + 1:b], axis=-1)
            if np.any(dots < 0.0):  # the far hemisphere: a lerp without a sign fix spins the long way
                flips.append(names[int(track.targets[c])])
    if flips:
        joints = f"{len(flips)} joints have" if len(flips) > 1 else "1 joint has"
        out.append(Finding.of("clip.quat-flip", f"{joints} consecutive keys in opposite hemispheres: "
                              + ", ".join(map(repr, flips[:5])), clip=clip.name, joint=flips[0]))
    return out


def _scales(clip, track, values, rest_scale, names) -> list[Finding]:
    rest = np.repeat(rest_scale[track.targets], np.diff(track.offsets), axis=0)
    moved = np.abs(values - rest).max(axis=-1) > 1e-4
    if not moved.any():
        return []  # constant scale tracks at the rest value: exporters write them, nothing moves
    joints = sorted({names[int(track.targets[c])] for c in np.searchsorted(track.offsets, np.flatnonzero(moved),
                                                                            side="right") - 1})
    return [Finding.of("clip.scale-keys", f"scales {len(joints)} joint{'s' * (len(joints) > 1)}: "
                       + ", ".join(map(repr, joints[:5])),
                       clip=clip.name, joint=joints[0])]
