"""Small glTF files with one defect each, made here (no third-party data), and the codes the audit
must find in each: the audit's own test library.

Each is a vertical chain of joints (1.8 m, a figure's height) skinning a strip of quads, with one
clip that bends it and returns (a closed loop).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from PIL import Image

from viewer.io.gltf_writer import GltfWriter

HEIGHT = 1.8


def chain(joints: int = 4, influences: int = 1, names=None, scale0=None, zero_bone: bool = False,
          singular_ibm: bool = False, clip: str = "loop", texture: tuple[int, int] | None = None,
          second_root: bool = False) -> GltfWriter:
    w = GltfWriter()
    step = HEIGHT / (joints - 1)
    ys = np.arange(joints) * step
    if zero_bone:
        ys[2] = ys[1]  # joint 2 on joint 1
    rows = np.repeat(ys, 2)
    pos = np.stack([np.tile([-0.1, 0.1], joints), rows, np.zeros(2 * joints)], 1).astype(np.float32)
    v = len(pos)
    sets = max(1, -(-influences // 4))
    k = np.arange(4 * sets)
    joint_ids = (np.arange(v)[:, None] // 2 + k[None]) % joints
    weights = np.where(k[None] < influences, 1.0 / influences, 0.0) * np.ones((v, 1))
    attrs = {"POSITION": w.accessor(pos, min_max=True)}
    for s in range(sets):
        attrs[f"JOINTS_{s}"] = w.accessor(joint_ids[:, 4 * s:4 * s + 4].astype(np.uint16))
        attrs[f"WEIGHTS_{s}"] = w.accessor(weights[:, 4 * s:4 * s + 4].astype(np.float32))
    quads = [[2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 2, 2 * i + 1, 2 * i + 3] for i in range(joints - 1)]
    prim = {"attributes": attrs, "indices": w.accessor(np.array(quads, np.uint16).reshape(-1))}
    if texture is not None:
        prim["material"] = w.material("big", texture_png=_png(texture))
        attrs["TEXCOORD_0"] = w.accessor(np.zeros((v, 2), np.float32))
    mesh = w.mesh([prim])
    names = names or [f"bone{i}" for i in range(joints)]
    ids = [w.node(names[joints - 1], translation=[0.0, float(ys[-1] - ys[-2]), 0.0])]
    for i in range(joints - 2, -1, -1):
        offset = float(ys[i] - ys[i - 1]) if i else 0.0
        extra = {"scale": list(scale0)} if i == 0 and scale0 is not None else {}
        ids.insert(0, w.node(names[i], translation=[0.0, offset, 0.0], children=[ids[0]], **extra))
    ibm = np.stack([np.eye(4)] * joints)
    ibm[:, 1, 3] = -ys
    if singular_ibm:
        ibm[1] = 0.0
    skin_joints = list(ids)
    roots = [ids[0]]
    if second_root:
        skin_joints.append(w.node("stray", translation=[0.5, 0.0, 0.0]))
        roots.append(skin_joints[-1])
    skin = w.skin(skin_joints, ibm if not second_root else np.concatenate([ibm, np.eye(4)[None]]))
    body = w.node("body", mesh=mesh, skin=skin)
    w.scene([body, *roots])
    _clip(w, ids, clip)
    return w


def _clip(w: GltfWriter, ids, kind: str) -> None:
    bend = [0, 0, np.sin(0.2), np.cos(0.2)]
    if kind == "loop":
        rot = np.array([[0, 0, 0, 1], bend, [0, 0, 0, 1]], np.float32)
        w.animation("bend", [(ids[1], "rotation", np.array([0.0, 0.5, 1.0]), rot, "LINEAR")])
    elif kind == "scale":
        s = np.array([[1, 1, 1], [1.5, 1.5, 1.5], [1, 1, 1]], np.float32)
        w.animation("grow", [(ids[1], "scale", np.array([0.0, 0.5, 1.0]), s, "LINEAR")])
    elif kind == "still":
        w.animation("pose", [(ids[1], "rotation", np.array([0.25]), np.array([bend], np.float32), "LINEAR")])


def _png(size: tuple[int, int]) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", size, (200, 120, 40)).save(buf, format="PNG")
    return buf.getvalue()


# file name -> (builder keywords, the codes the audit must find: exactly these)
DEFECTS = {
    "clean.glb": ({}, set()),
    "influences6.glb": ({"influences": 6}, {"skin.influences-4"}),
    "influences12.glb": ({"influences": 12}, {"skin.influences-8"}),
    "palette300.glb": ({"joints": 300}, {"skin.palette"}),
    "singular_bind.glb": ({"singular_ibm": True}, {"skin.inverse-bind"}),
    "mirrored_root.glb": ({"scale0": [-1.0, 1.0, 1.0]}, {"skin.joint-mirror"}),
    "collapsed_root.glb": ({"scale0": [1.0, 1.0, 0.0]}, {"skin.joint-scale"}),  # flat in z: the strip is too
    "same_names.glb": ({"names": ["hip", "spine", "spine", "head"]}, {"skeleton.duplicate-names"}),
    "two_roots.glb": ({"second_root": True}, {"skeleton.roots"}),
    "zero_bone.glb": ({"zero_bone": True}, {"skeleton.zero-bone"}),
    "scale_keys.glb": ({"clip": "scale"}, {"clip.scale-keys"}),
    "still_clip.glb": ({"clip": "still"}, {"clip.duration"}),
    "huge_texture.glb": ({"texture": (4100, 4)}, {"material.texture-size"}),
}


def write_defects(folder: Path) -> dict[str, set[str]]:
    """Every DEFECTS file under ``folder``; {path: expected codes}."""
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    for name, (kw, codes) in DEFECTS.items():
        chain(**kw).save_glb(folder / name)
        out[str(folder / name)] = codes
    return out
