"""FBX (binary and ASCII, 6.x to 7.x) into the runtime model, through ufbx in a child process.

The parse runs in viewer.io.fbx_worker, a separate process (fbx_process starts it), so that a
crash in the native library on a bad file is an ``error:`` line here, never the end of the
viewer. The worker hands back plain arrays (fbx_protocol: no pickles); everything is checked
again here before use, by one module per concept over an FbxContext, as glTF and .x are read.

What the runtime gets: every FBX node as a joint (fbx_nodes: its local TRS from ufbx's full
transform chain; Y up, metres, right-handed, converted by ufbx at load), meshes triangulated as
fans with one vertex per distinct (position, normal, uv, colour) corner, split per material
(fbx_mesh), skins from the clusters (fbx_skins: inverse bind = the cluster's geometry-to-bone
matrix, influences reduced to four or eight as glTF's are), blend shapes as morph targets
(fbx_morph), and every animation stack with keys as a clip (fbx_animations: T / R / S as CUBICSPLINE
with the curves' slopes, blend weights LINEAR) whose keys follow ufbx's evaluation of the curves
between the file's keys (fbx_stacks, fbx_sampling).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ..anim.morph import build_layout
from ..errors import ModelError
from ..model import Model
from . import fbx_animations
from .budget import Budget
from .fbx_context import FbxContext
from .fbx_materials import read_materials
from .fbx_meshes import read_meshes
from .fbx_nodes import read_skeleton
from .fbx_process import check_file, parse_in_worker

AXIS_NAMES = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")  # ufbx's coordinate axis values; 6 is unknown
__all__ = ["load_fbx", "parse_in_worker"]  # parse_in_worker: also `viewer bench --parse`'s


def load_fbx(path: str | Path) -> Model:
    path = Path(path)
    budget = Budget(path)
    budget.add_input(check_file(path))
    data = parse_in_worker(path, fbx_animations.key_cap(budget))
    try:
        return build(FbxContext(path, data["meta"], data["arrays"], budget))
    except (KeyError, IndexError, ValueError, TypeError) as e:
        raise ModelError(path, f"malformed FBX data ({type(e).__name__}: {e})") from None


def build(ctx: FbxContext) -> Model:
    skeleton = read_skeleton(ctx)
    materials = read_materials(ctx)
    meshes, skins, rest_weights, origin = read_meshes(ctx, len(materials))
    skeleton = dataclasses.replace(skeleton, morph=build_layout(skeleton.joint_count, rest_weights))
    clips = fbx_animations.read_clips(ctx, meshes, origin)
    ctx.warnings.extend(ctx.stats.warnings())
    return Model(path=ctx.path, format="fbx", skeleton=skeleton, skins=skins, meshes=meshes,
                 materials=materials, clips=clips, warnings=ctx.warnings, source=_source(ctx, skeleton, meshes, clips))


def _source(ctx: FbxContext, skeleton, meshes, clips) -> dict:
    f = ctx.meta["file"]
    axes = [AXIS_NAMES[a] if 0 <= a < 6 else None for a in f.get("axes", [6, 6, 6])]
    version = f["version"]
    added = sum(int(c.get("added_keys", 0)) for c in ctx.meta.get("clips", []))
    source = {"node_count": skeleton.joint_count, "scenes": [], "default_scene": None,
              "fbx_version": version, "fbx_encoding": "ascii" if f["ascii"] else "binary",
              "creator": f.get("creator", ""), "frame_rate": f["fps"], "unit_m": f["unit_m"],
              "morph_targets": any(m.target_names for m in meshes), "curve_keys_added": added,
              **ctx.stats.as_dict(),
              "summary": (f"FBX {version // 1000}.{version % 1000 // 100} {'ASCII' if f['ascii'] else 'binary'}"
                          f", {f['fps']:g} fps, {f['unit_m']:g} m per unit"
                          f", axes {_axes_text(axes)}, converted to Y up metres"
                          + (f"; clips keyed at the curves' keys, {added} keys added between them where the "
                             "curves bend" if clips else ""))}
    if all(axes):
        source["up_axis"] = "y"  # declared, and ufbx converted it already
        source["declared_up"] = axes[1]
    return source


def _axes_text(axes: list) -> str:
    if not all(axes):
        return "not declared"
    return f"declared (right {axes[0]}, up {axes[1]}, front {axes[2]})"
