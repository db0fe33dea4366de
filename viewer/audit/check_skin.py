"""Skin checks: weights, influence counts, palette size, repaired binds, joint scale."""

from __future__ import annotations

import re

import numpy as np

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
    """Skin joints whose rest scale has a zero or negative component (mirrored or collapsed)."""
    skel = model.skeleton
    used = np.unique(np.concatenate([s.joints for s in model.skins])) if model.skins else np.zeros(0, int)
    bad = [int(j) for j in used if np.any(skel.rest_scale[j] <= 0)]
    out = []
    for j in bad[:20]:
        s = ", ".join(f"{v:g}" for v in skel.rest_scale[j])
        out.append(Finding.of("skin.joint-scale", f"joint {skel.names[j]!r} has rest scale ({s})", joint=skel.names[j]))
    if len(bad) > 20:
        out.append(Finding.of("skin.joint-scale", f"{len(bad) - 20} more joints with zero or negative scale"))
    return out
