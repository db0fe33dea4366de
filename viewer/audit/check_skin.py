"""Skin checks: weights, influence counts, palette size, repaired binds, joint scale."""

from __future__ import annotations

import re

import numpy as np

from .facts import skin_joints
from .records import Finding

PALETTE_JOINTS = 256  # mat4s in 16 KiB: GL_MAX_UNIFORM_BLOCK_SIZE's minimum on WebGL2 / GLES 3.0
_REPAIRED = re.compile(r"singular inverse bind matrix for joint (.+?); bound")


def check_skin(model) -> list[Finding]:
    src = model.source
    out = []
    unweighted = int(src.get("unweighted_vertices", 0))
    if unweighted:
        out.append(Finding.of("skin.unweighted", f"{unweighted} skinned vertices have no weight"))
    renormalized = int(src.get("renormalized_vertices", 0))
    if renormalized:
        out.append(Finding.of("skin.weight-sum", f"{renormalized} vertices have weights not summing to 1"))
    most = int(src.get("max_influences", 0))
    if most > 8:
        out.append(Finding.of("skin.influences-8", f"up to {most} influences per vertex; "
                              f"{int(src.get('reduced_vertices', 0))} vertices reduced on load"))
    elif most > 4:
        out.append(Finding.of("skin.influences-4", f"up to {most} influences per vertex"))
    for skin in model.skins:
        if len(skin.joints) > PALETTE_JOINTS:
            out.append(Finding.of("skin.palette", f"skin {skin.name!r} has {len(skin.joints)} joints "
                                  f"(a 16 KiB uniform block holds {PALETTE_JOINTS})"))
    for w in model.warnings:
        m = _REPAIRED.search(w)
        if m:
            out.append(Finding.of("skin.inverse-bind", w, joint=m.group(1).strip("'\"")))
    out += _joint_scale(model)
    return out


def _joint_scale(model) -> list[Finding]:
    """Skin joints whose rest scale has a zero component (collapsed: an error) or a negative one
    (mirrored: legal in glTF, a warning, since engines handle it differently)."""
    skel = model.skeleton
    used = skin_joints(model)
    scale = skel.rest_scale[used]
    out = []
    for code, bad in (("skin.joint-scale", np.any(np.abs(scale) < 1e-12, axis=1)),
                      ("skin.joint-mirror", np.any(scale < 0, axis=1) & ~np.any(np.abs(scale) < 1e-12, axis=1))):
        joints = [int(j) for j in used[bad]]
        if joints:
            names = [skel.names[j] for j in joints]
            shown = ", ".join(f"{n!r} ({', '.join(f'{v:g}' for v in skel.rest_scale[j])})"
                              for n, j in zip(names[:5], joints, strict=False))
            out.append(Finding.of(code, f"{len(joints)} joint{'s' * (len(joints) > 1)} with rest scale {shown}"
                                  + (" ..." if len(joints) > 5 else ""), joint=names[0]))
    return out
