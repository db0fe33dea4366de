"""The retarget workspace: a window over a motion retargeted onto the model (--motion, "load
motion..."), with the source's skeleton drawn beside the character in the view, the bone map as a
table whose every target joint (mapped or not: any bone may be mapped) takes a source joint from a
dropdown (or stays at rest), a hip height offset and snap-to-floor; Apply retargets again with the
user's edits alone (playback.retarget_edit: the automatic pairs keep their slots) and Save map writes
the JSON `--bone-map` reads, by default under the config folder (never into the working directory),
the map only: the hip offset and snap live in the window's session."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from imgui_bundle import imgui

from ..anim.pose import evaluate
from ..playback.retarget_edit import map_as_overrides, source_clip
from . import layout
from .bones import bone_mask
from .files import config_dir
from .overlay import project

REST = "(at rest)"
_WS: dict = {"clip": None, "edits": {}, "offset": 0.0, "snap": False, "path": None}


def open_for(name: str) -> None:
    _WS.update(clip=name, edits={}, offset=0.0, snap=False, path=None)


def default_map_path(model, name: str) -> Path:
    """Where Save map writes unless told: the config folder's bone_maps/MODEL.CLIP.json (a default
    relative to the working directory wrote into the repository)."""
    clip = re.sub(r"[^\w.-]+", "_", name)
    return config_dir() / "bone_maps" / f"{Path(model.path).stem}.{clip}.json"


def resolved(path: str) -> Path:
    """The file a typed path names (~ expanded, relative to the working directory)."""
    return Path(path).expanduser().resolve()


def showing(model):
    """(clip name, source model, bone map) of the motion the workspace is open on, or None."""
    entry = model.source.get("bone_maps", {}).get(_WS["clip"])
    return None if entry is None else (_WS["clip"], *entry)


def edited_map(model, source, bm) -> dict:
    """The map as the table shows it: the current one with the user's edits over it."""
    return {**map_as_overrides(bm, source, model), **_WS["edits"]}


def draw_workspace(host, requests) -> None:
    shown = showing(host.model)
    if shown is None:
        return
    name, source, bm = shown
    scale = host.ui_scale
    imgui.set_next_window_size((560 * scale, 600 * scale), imgui.Cond_.first_use_ever)
    opened, keep = imgui.begin(f"Retarget workspace: {name}", True)
    layout.show("retarget workspace", name)
    if opened:
        imgui.text_wrapped(f"{source.path.name} -> {host.model.path.name}: {len(bm.pairs)} joints mapped; the "
                           "source stands beside the character in the view")
        overrides = edited_map(host.model, source, bm)
        _table(host.model, source, bm, overrides)
        _, _WS["offset"] = imgui.slider_float("hip height offset", _WS["offset"], -0.5, 0.5, "%.3f m")
        imgui.set_item_tooltip("moves the retargeted hips up (or down) by this much, in metres")
        _, _WS["snap"] = imgui.checkbox("snap to floor", _WS["snap"])
        imgui.set_item_tooltip("first puts the soles' lowest point over the clip on the floor")
        if imgui.button("Apply"):
            requests.retarget = (name, dict(_WS["edits"]), float(_WS["offset"]), bool(_WS["snap"]))
        layout.mark("workspace apply")
        _save_row(host.model, name, overrides, requests)
    imgui.end()
    if not keep:
        _WS["clip"] = None


def _save_row(model, name: str, overrides: dict, requests) -> None:
    """The map's path (default under the config folder), where it resolves to, and Save map."""
    if _WS["path"] is None:
        _WS["path"] = str(default_map_path(model, name))
    imgui.same_line()
    _, _WS["path"] = imgui.input_text("##map path", _WS["path"])
    imgui.same_line()
    if imgui.button("Save map"):
        requests.save_bone_map = (_WS["path"], overrides)
    layout.mark("workspace save")
    target = resolved(_WS["path"]) if _WS["path"].strip() else None
    imgui.text_disabled(f"saves to {target}; the map only: the hip offset and snap are not in it "
                        "(the window's session keeps them)")
    layout.show("workspace map path", str(target))


def _rows(model, overrides: dict) -> list[tuple[str, str | None]]:
    """Every bone of the target (ui.bones) in skeleton order with its source joint, or None (at rest
    or not mapped): any target joint may be mapped, not only those the map found."""
    names = model.skeleton.names
    return [(names[j], overrides.get(names[j])) for j in np.flatnonzero(bone_mask(model))]


def _table(model, source, bm, overrides: dict) -> None:
    """One row per target bone: its name and humanoid slot (or how it was paired), and a dropdown of
    the source's joints; headed "target (slot)" / "source"."""
    items = [REST] + list(source.skeleton.names)
    slot_of = {j: s for s, j in bm.target.joints.items()}
    rows = _rows(model, overrides)
    flags = (imgui.TableFlags_.borders_inner_v | imgui.TableFlags_.row_bg | imgui.TableFlags_.scroll_y
             | imgui.TableFlags_.resizable)
    if imgui.begin_table("bone map", 2, flags, (0, -4.4 * imgui.get_frame_height_with_spacing())):
        imgui.table_setup_scroll_freeze(0, 1)
        imgui.table_setup_column("target (slot)")
        imgui.table_setup_column("source")
        imgui.table_headers_row()
        for tname, sname in rows:
            t = model.skeleton.index(tname)
            imgui.table_next_row()
            imgui.table_next_column()
            slot = slot_of.get(t, bm.slot.get(t, "name" if t in bm.pairs else "unmapped"))
            (imgui.text if sname is not None else imgui.text_disabled)(f"{tname}  ({slot})")
            imgui.table_next_column()
            imgui.push_id(tname)
            imgui.set_next_item_width(-1)
            changed, k = imgui.combo("##source", items.index(sname) if sname in items else 0, items)
            if changed:
                _WS["edits"][tname] = None if k == 0 else items[k]
            imgui.pop_id()
        imgui.end_table()
    layout.show("workspace rows", len(rows))
    layout.show("workspace headers", "target (slot) | source")


def draw_source(model, now: float, target_world: np.ndarray, view_proj, viewport) -> None:
    """The source's skeleton at the motion's clip time ``now``, scaled to the character's legs and
    standing beside it (a leg and a half to its right)."""
    shown = showing(model)
    if shown is None:
        return
    name, source, bm = shown
    clip = source_clip(source, name)
    world = evaluate(source.skeleton, [], clip, np.array([clip.start + now])).world[0, :, :3, 3]
    s = bm.target.leg_length / max(bm.source.leg_length, 1e-9)
    hs, ht = bm.source.joints.get("hips", 0), bm.target.joints.get("hips", 0)
    beside = target_world[ht, :3, 3] + np.array([1.5 * bm.target.leg_length, 0.0, 0.0])
    pts = (world - world[hs]) * s + np.array([beside[0], world[hs, 1] * s, beside[2]])
    parents = source.skeleton.parents
    kids = np.flatnonzero(parents >= 0)
    a, b = project(view_proj, pts[kids], viewport), project(view_proj, pts[parents[kids]], viewport)
    draw, col = imgui.get_background_draw_list(), imgui.get_color_u32((0.95, 0.6, 0.3, 0.95))
    for p, q in zip(a, b, strict=True):
        if np.isfinite(p).all() and np.isfinite(q).all():
            draw.add_line((float(p[0]), float(p[1])), (float(q[0]), float(q[1])), col, 2.0)
    top = project(view_proj, pts[np.argmax(pts[:, 1])][None], viewport)[0]
    if np.isfinite(top).all():
        draw.add_text((float(top[0]) - 20, float(top[1]) - 20), col, f"source: {source.path.name}")
    layout.show("workspace source", int(len(kids)))
