"""The bone inspector: the selected joint's local and world transform, as translation,
rotation (Euler XYZ in degrees and the quaternion) and scale, live with the playback."""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui

from ..anim.transform import decompose
from . import layout


def euler_xyz(q: np.ndarray) -> np.ndarray:
    """Degrees (x, y, z) with R = Rz(z) @ Ry(y) @ Rx(x) (Blender's "XYZ Euler") of quaternion (x, y, z, w).
    The panel says so in the row's tooltip."""
    x, y, z, w = (float(v) for v in q)
    r20 = 2 * (x * z - w * y)
    r21, r22 = 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
    r10, r00 = 2 * (x * y + w * z), 1 - 2 * (y * y + z * z)
    return np.degrees([np.arctan2(r21, r22), np.arcsin(np.clip(-r20, -1.0, 1.0)), np.arctan2(r10, r00)])


def trs_rows(m: np.ndarray) -> dict[str, list[float]]:
    t, r, s = decompose(np.asarray(m, float)[None])
    q = r[0] * (1.0 if r[0][3] >= 0 else -1.0)  # w >= 0: one of the two equal quaternions, always the same
    return {"translation": [float(v) for v in t[0]], "euler deg": [float(v) for v in euler_xyz(q)],
            "quat xyzw": [float(v) for v in q], "scale": [float(v) for v in s[0]]}


def draw_inspector(host, joint: int):
    if host.inspect is None:
        return
    local, world, note = host.inspect(joint)
    skel = host.model.skeleton
    parent = int(skel.parents[joint])
    imgui.text(f"{skel.names[joint]} (joint {joint}, parent {skel.names[parent] if parent >= 0 else 'none'})")
    shown = {}
    for title, m in (("local (relative to the parent)", local), ("world", world)):
        rows = trs_rows(m)
        shown[title.split(" ")[0]] = rows
        imgui.separator_text(title)
        flags = imgui.TableFlags_.sizing_stretch_same | imgui.TableFlags_.row_bg
        if imgui.begin_table(f"trs {title}", 5, flags):
            imgui.table_setup_column("", imgui.TableColumnFlags_.width_fixed, imgui.calc_text_size("translation").x)
            for axis in "xyzw":
                imgui.table_setup_column(axis)
            for name, values in rows.items():
                imgui.table_next_row()
                imgui.table_next_column()
                imgui.text_disabled(name)
                for k in range(4):
                    imgui.table_next_column()
                    if k < len(values):
                        v = values[k]
                        imgui.text(f"{v:.4f}" if abs(v) < 1e4 else f"{v:.4g}")
            imgui.end_table()
    if note:
        imgui.text_disabled(note)
    layout.show("inspector", shown)
