"""Shake presets as a person reads them: the panel's float32 sliders hand back 0.30000001192092896
for 0.3; presets are written rounded to 6 significant digits."""

from __future__ import annotations

import dataclasses

from ..playback.state import ShakeParams

DIGITS = 6


def round_sig(x: float, digits: int = DIGITS) -> float:
    return float(f"{float(x):.{digits}g}")


def rounded_shake(params: ShakeParams) -> ShakeParams:
    return dataclasses.replace(
        params, speed=round_sig(params.speed), amplitude=round_sig(params.amplitude),
        attenuation=round_sig(params.attenuation), fade=round_sig(params.fade),
        trans=tuple(round_sig(v) for v in params.trans), rot=tuple(round_sig(v) for v in params.rot))
