"""Build a test library for `viewer audit` from the shared models: clean copies, renamed and rescaled
copies, and broken copies each made with one defect on purpose, with a manifest of the codes the
audit must find in each.

    python tools/make_audit_library.py OUT [--shared ../shared/models] [--copies N]

OUT/manifest.json maps each file (relative to OUT) to {"expect": [codes], "from": source}. With
--copies N the clean part is repeated N times (each copy's joints renamed), for throughput runs.
The shared models are third-party: the library is made under OUT, never in the repository.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import numpy as np
import pygltflib

ROOT = Path(__file__).resolve().parent.parent

CLEAN = ["gltf/khronos/CesiumMan.glb", "gltf/khronos/RiggedFigure.glb", "gltf/khronos/RiggedSimple.glb",
         "gltf/threejs/Xbot.glb", "gltf/khronos/BoxAnimated.glb", "bvh/01_01.bvh", "fbx/mixamo.fbx"]


# --- glTF: the document and its binary chunk, edited in place ---------------------------------------------------

def _open(path: Path) -> tuple[pygltflib.GLTF2, bytearray]:
    g = pygltflib.GLTF2().load(str(path))
    return g, bytearray(g.binary_blob())


def _array(g, blob: bytearray, accessor: int) -> np.ndarray:
    """A writable float32 view of a tightly packed accessor inside ``blob``."""
    acc = g.accessors[accessor]
    view = g.bufferViews[acc.bufferView]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}[acc.type]
    assert acc.componentType == pygltflib.FLOAT and view.byteStride in (None, 4 * width)
    start = (view.byteOffset or 0) + (acc.byteOffset or 0)
    return np.frombuffer(blob, np.float32, acc.count * width, start).reshape(acc.count, width)


def _save(g, blob: bytearray, path: Path) -> None:
    g.set_binary_blob(bytes(blob))
    g.save_binary(str(path))


def _samplers(g, path: str):
    """(input accessor, output accessor) of every sampler animating ``path``."""
    for anim in g.animations:
        for ch in anim.channels:
            if ch.target.path == path:
                s = anim.samplers[ch.sampler]
                yield s.input, s.output, ch.target.node


def _root_matrix(g, extra: np.ndarray) -> None:
    """Premultiply the scene's root nodes by ``extra`` (column-major as glTF stores matrices)."""
    from viewer.anim import quat

    for i in g.scenes[g.scene or 0].nodes:
        node = g.nodes[i]
        if node.matrix:
            m = np.array(node.matrix, float).reshape(4, 4).T
        else:
            m = np.eye(4)
            rotation = quat.to_matrix(np.array(node.rotation or [0, 0, 0, 1], float))
            m[:3, :3] = rotation * np.array(node.scale or [1, 1, 1])
            m[:3, 3] = node.translation or [0, 0, 0]
        node.matrix = (extra @ m).T.reshape(-1).tolist()
        node.rotation = node.scale = node.translation = None


def _gltf_defects(src: Path, out: Path) -> dict:
    """Broken copies of a skinned, animated GLB (CesiumMan): one defect each."""
    made = {}

    def copy(name, codes, edit):
        g, blob = _open(src)
        edit(g, blob)
        _save(g, blob, out / name)
        made[name] = codes

    for name, codes, edit in DEFECTS:
        copy(name, codes, edit)
    data = src.read_bytes()
    (out / "cesium_truncated.glb").write_bytes(data[: len(data) // 2])
    made["cesium_truncated.glb"] = ["load.error"]
    return made


def _edit_first(g, blob, path, edit) -> None:
    _, output, _ = next(_samplers(g, path))
    edit(_array(g, blob, output))


def _edit_all(g, blob, path, edit) -> None:
    for output in dict.fromkeys(o for _, o, _ in _samplers(g, path)):
        edit(_array(g, blob, output))


def _flip_alternate(a: np.ndarray) -> None:
    a[1::2] *= -1.0  # the same rotations, every other key in the opposite hemisphere


def _fling_limb(g, blob) -> None:
    """One key of a limb's translation a thousand times further out: the mesh tears at that frame
    (a limb, not the root: moving the root only carries the whole figure away)."""
    _, output, _ = max(_samplers(g, "translation"), key=lambda s: s[2])
    a = _array(g, blob, output)
    a[len(a) // 2] *= 1000.0


def _swap_times(g, blob) -> None:
    times = _array(g, blob, next(_samplers(g, "rotation"))[0])
    times[[1, 2]] = times[[2, 1]]


def _pop_seam(g, blob) -> None:
    """The last key of the root-most rotation turned 20 degrees: the loop no longer closes."""
    from viewer.anim import quat

    _, output, _ = min(_samplers(g, "rotation"), key=lambda s: s[2])
    a = _array(g, blob, output)
    turn = np.array([np.sin(np.radians(10.0)), 0.0, 0.0, np.cos(np.radians(10.0))])
    a[-1] = quat.multiply(turn, a[-1].astype(float)).astype(np.float32)


def _weights(g, blob, edit) -> None:
    for mesh in g.meshes:
        for prim in mesh.primitives:
            if prim.attributes.WEIGHTS_0 is not None:
                edit(_array(g, blob, prim.attributes.WEIGHTS_0))


def _require_unknown(g, _blob) -> None:
    g.extensionsUsed = list(g.extensionsUsed or []) + ["EXT_made_up_for_the_audit"]
    g.extensionsRequired = list(g.extensionsRequired or []) + ["EXT_made_up_for_the_audit"]


def _scaled(g, _blob) -> None:
    _root_matrix(g, np.diag([100.0, 100.0, 100.0, 1.0]))


def _lying(g, _blob) -> None:
    lie = np.eye(4)
    lie[1:3, 1:3] = [[0.0, -1.0], [1.0, 0.0]]  # 90 degrees about X: up becomes forward
    _root_matrix(g, lie)


def _renamed(g, _blob) -> None:
    for k, n in enumerate(g.nodes):
        n.name = f"Bip01_{k:02d}"  # names that say nothing: the humanoid is found by its shape


def _nan_key(g, blob) -> None:
    _edit_first(g, blob, "rotation", lambda a: a.__setitem__((3, 0), np.nan))


def _long_quats(g, blob) -> None:
    _edit_all(g, blob, "rotation", lambda a: a.__imul__(1.2))


def _flipped_quats(g, blob) -> None:
    _edit_all(g, blob, "rotation", _flip_alternate)


def _unweighted(g, blob) -> None:
    _weights(g, blob, lambda w: w[:50].__imul__(0.0))


def _half_weights(g, blob) -> None:
    _weights(g, blob, lambda w: w.__imul__(0.5))


# name, the codes the audit must find (exactly), the edit
DEFECTS = [
    ("cesium_x100.glb", ["skeleton.units"], _scaled),
    ("cesium_lying.glb", ["skeleton.lying-down"], _lying),
    ("cesium_renamed.glb", [], _renamed),
    ("cesium_nan.glb", ["clip.nan"], _nan_key),
    ("cesium_quat_norm.glb", ["clip.quat-norm"], _long_quats),
    ("cesium_quat_flip.glb", ["clip.quat-flip"], _flipped_quats),
    ("cesium_keys_order.glb", ["clip.keys-order"], _swap_times),
    ("cesium_seam.glb", ["clip.loop-seam"], _pop_seam),
    ("cesium_blowup.glb", ["clip.blowup"], _fling_limb),
    ("cesium_unweighted.glb", ["skin.unweighted"], _unweighted),
    ("cesium_weights_half.glb", ["skin.weight-sum"], _half_weights),
    ("cesium_required_ext.glb", ["material.extension"], _require_unknown),
]


# --- BVH: the motion block's numbers, edited ---------------------------------------------------------------------

def _bvh_parts(src: Path):
    text = src.read_text()
    head, motion = text.split("MOTION", 1)
    lines = motion.strip().splitlines()
    frame_time = float(lines[1].split(":")[1])
    frames = np.array([[float(v) for v in ln.split()] for ln in lines[2:]])
    return head, frame_time, frames


def _bvh_write(path: Path, head: str, frame_time: float, frames: np.ndarray) -> None:
    body = "\n".join(" ".join(f"{v:.5f}" for v in row) for row in frames)
    path.write_text(f"{head}MOTION\nFrames: {len(frames)}\nFrame Time: {frame_time:.7f}\n{body}\n")


def _bvh_defects(src: Path, out: Path) -> dict:
    head, dt, frames = _bvh_parts(src)
    unit = 0.0564444  # metres per unit in the CMU files (the reader's "cmu" guess)
    loop = np.concatenate([frames[:600], frames[599::-1]])  # there and back: a cycle that closes
    made = {"walk_pingpong.bvh": ["warn.units"]}
    _bvh_write(out / "walk_pingpong.bvh", head, dt, loop)
    sinks = loop.copy()
    sinks[:, 1] -= np.linspace(0.0, 0.25 / unit, len(sinks))  # 25 cm lower by the end of the cycle
    _bvh_write(out / "walk_sinks.bvh", head, dt, sinks)
    made["walk_sinks.bvh"] = ["warn.units", "clip.root-drift", "clip.loop-seam"]
    skates = frames.copy()
    skates[:, 0] += np.arange(len(skates)) * dt * 0.25 / unit  # the whole body slides 25 cm/s along X
    _bvh_write(out / "walk_skates.bvh", head, dt, skates)
    made["walk_skates.bvh"] = ["warn.units", "clip.root-motion", "clip.foot-skate"]
    (out / "bvh_truncated.bvh").write_text(src.read_text()[:2000])
    made["bvh_truncated.bvh"] = ["load.error"]
    return made


def build(out: Path, shared: Path, copies: int = 0) -> dict:
    """Write the library under ``out``; the manifest (also written to out/manifest.json)."""
    out.mkdir(parents=True, exist_ok=True)
    manifest = {}
    broken = out / "broken"
    broken.mkdir(exist_ok=True)
    for name, codes in _gltf_defects(shared / "gltf/khronos/CesiumMan.glb", broken).items():
        manifest[f"broken/{name}"] = {"expect": codes, "from": "gltf/khronos/CesiumMan.glb"}
    for name, codes in _bvh_defects(shared / "bvh/01_01.bvh", broken).items():
        manifest[f"broken/{name}"] = {"expect": codes, "from": "bvh/01_01.bvh"}
    shutil.copy(shared / "x/tiny.x", broken / "tiny_no_texture.x")  # its .dds left behind
    manifest["broken/tiny_no_texture.x"] = {"expect": ["warn.texture", "skeleton.units"], "from": "x/tiny.x"}
    for k in range(copies):
        folder = out / f"clean{k:03d}"
        folder.mkdir(exist_ok=True)
        for rel in CLEAN:
            target = folder / (Path(rel).stem + (f"_{k}" if k else "") + Path(rel).suffix)
            if rel.endswith(".glb") and k:
                g, blob = _open(shared / rel)
                for j, n in enumerate(g.nodes):
                    n.name = f"{n.name or 'node'}_{k}_{j}"  # renamed joints: new bytes, the same character
                _save(g, blob, target)
            else:
                shutil.copy(shared / rel, target)
            manifest[str(target.relative_to(out))] = {"expect": None, "from": rel}
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1))
    return manifest


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out")
    p.add_argument("--shared", default=str(ROOT.parent / "shared" / "models"))
    p.add_argument("--copies", type=int, default=1, help="clean copies of the shared set (default 1)")
    args = p.parse_args()
    shared = Path(args.shared)
    if not (shared / "gltf/khronos/CesiumMan.glb").is_file():
        print(f"error: no shared models at {shared}", file=sys.stderr)
        return 2
    manifest = build(Path(args.out), shared, args.copies)
    print(f"{len(manifest)} files in {args.out} (manifest.json says what each must show)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
