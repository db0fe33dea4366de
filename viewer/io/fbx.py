"""FBX (binary and ASCII, 6.x to 7.x) into the runtime model, through ufbx in a child process.

The parse runs in viewer.io.fbx_worker, a separate process, so that a crash in the native
library on a bad file is an ``error:`` line here, never the end of the viewer. The worker hands
back plain arrays (an .npz without pickles); everything is checked again here before use.

What the runtime gets: every FBX node as a joint (its local TRS from ufbx's full transform
chain; Y up, metres, right-handed, converted by ufbx at load), meshes triangulated as fans with
one vertex per distinct (position, normal, uv, colour) corner, split per material, skins from
the clusters (inverse bind = the cluster's geometry-to-bone matrix, > 4 influences reduced to
the 4 largest and renormalised as glTF's are), blend shapes kept in ``source`` for the morph
work, and every animation stack with keys as a LINEAR clip: ufbx keeps the file's linear keys
where they are and resamples curve segments at the file's frame rate.
"""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np

from ..anim.clip import Channel, MorphChannel, build_clip
from ..anim.mesh import Primitive, Skin, SkinnedMesh
from ..anim.skeleton import Skeleton
from ..errors import ModelError
from ..model import Material, Model
from . import geometry
from .fbx_mesh import MeshBuilder
from .fbx_worker import MAGIC
from .files import MAX_FILE_BYTES, read_file
from .reader_common import read_only, unique_names

TIMEOUT_S = 60.0  # for the parse of any file, plus TIMEOUT_S_PER_MB per megabyte of it
TIMEOUT_S_PER_MB = 1.0
AXIS_NAMES = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")  # ufbx's coordinate axis values; 6 is unknown


def load_fbx(path: str | Path) -> Model:
    path = Path(path)
    data = parse_in_worker(path)
    try:
        return _Builder(path, data).build()
    except (KeyError, IndexError, ValueError, TypeError) as e:
        raise ModelError(path, f"malformed FBX data ({type(e).__name__}: {e})") from None


def parse_in_worker(path: Path) -> dict:
    """Run the ufbx parse in a child process: {"meta": dict, "arrays": {name: array}}."""
    timeout = TIMEOUT_S + TIMEOUT_S_PER_MB * _check_file(path) / 1e6
    package_root = str(Path(__file__).resolve().parents[2])  # so the child imports this very package
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [package_root, os.environ.get("PYTHONPATH")])))
    try:
        proc = subprocess.run([sys.executable, "-m", "viewer.io.fbx_worker", str(path.resolve())],
                              capture_output=True, timeout=timeout, env=env, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        raise ModelError(path, f"the FBX parser took longer than {timeout:.0f} s; stopped") from None
    except OSError as e:
        raise ModelError(path, f"cannot start the FBX parser ({e.strerror or e})") from None
    if proc.returncode < 0:
        raise ModelError(path, f"the FBX library crashed reading the file (signal {-proc.returncode}); "
                               "the file is probably damaged")
    if proc.returncode != 0:
        lines = proc.stderr.decode("utf-8", "replace").strip().splitlines()
        raise ModelError(path, f"cannot read FBX: {_reason(lines[-1] if lines else 'unknown error')}")
    try:
        meta, arrays = decode(proc.stdout)
    except (ValueError, KeyError, TypeError, struct.error) as e:
        raise ModelError(path, f"the FBX parser returned unreadable data ({e})") from None
    return {"meta": meta, "arrays": arrays}


DTYPES = {"d": np.float64, "q": np.int64, "I": np.uint32, "B": np.uint8}


def decode(out: bytes) -> tuple[dict, dict]:
    """The worker's output (see fbx_worker.Extract.write) as (meta, arrays), views into ``out``."""
    if out[:8] != MAGIC:
        raise ValueError("no header")
    (size,) = struct.unpack("<Q", out[8:16])
    header = json.loads(out[16:16 + size])
    body = memoryview(out)[16 + size:]
    arrays = {}
    for name, a in header["arrays"].items():
        start, nbytes = int(a["offset"]), int(a["nbytes"])
        if start < 0 or start + nbytes > len(body):
            raise ValueError(f"array {name} lies outside the output")
        flat = np.frombuffer(body[start:start + nbytes], DTYPES[a["dtype"]])
        arrays[name] = flat.reshape([-1, *a["shape"][1:]])
    return header["meta"], arrays


def _check_file(path: Path) -> int:
    """The file's size, once it is known to be a readable, non-empty file within the limit."""
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise ModelError(path, f"no such file: {path}") from None
    except OSError as e:
        raise ModelError(path, f"cannot read {path}: {e.strerror}") from None
    if path.is_dir():
        raise ModelError(path, f"{path} is a directory, not a file")
    if size > MAX_FILE_BYTES:
        raise ModelError(path, f"{path.name} is {size} bytes, larger than the {MAX_FILE_BYTES} limit")
    if size == 0:
        raise ModelError(path, "the file is empty")
    return size


def _reason(line: str) -> str:
    """ufbx's error names as words: 'TruncatedFileError: Truncated file' -> 'truncated file'."""
    _, _, text = line.partition(": ")
    return (text or line).strip().rstrip(".")[:200]


class _Builder:
    def __init__(self, path: Path, data: dict):
        self.path = path
        self.meta, self.arrays = data["meta"], data["arrays"]
        self.warnings: list[str] = list(dict.fromkeys(self.meta.get("warnings", [])))

    def fail(self, problem: str):
        raise ModelError(self.path, problem)

    def array(self, name: str, shape_tail: tuple = (), dtype=None) -> np.ndarray:
        a = self.arrays.get(name)
        if a is None:
            self.fail(f"the FBX parser returned no {name}")
        if a.shape[1:] != shape_tail:
            self.fail(f"the FBX parser returned {name} of shape {a.shape}")
        if dtype is not None and a.dtype.kind == "f" and not np.all(np.isfinite(a)):
            self.fail(f"{_what(name)} holds NaN or infinite values")
        return a if dtype is None else a.astype(dtype)

    def build(self) -> Model:
        skeleton = self._skeleton()
        materials = self._materials()
        meshes, skins, stats, shapes = self._meshes(len(materials))
        clips = self._clips()
        f = self.meta["file"]
        axes = [AXIS_NAMES[a] if 0 <= a < 6 else None for a in f.get("axes", [6, 6, 6])]
        up = axes[1]
        version = f["version"]
        source = {"node_count": skeleton.joint_count, "scenes": [], "default_scene": None,
                  "fbx_version": version, "fbx_encoding": "ascii" if f["ascii"] else "binary",
                  "creator": f.get("creator", ""), "frame_rate": f["fps"], "unit_m": f["unit_m"],
                  "blend_shapes": shapes, "morph_targets": bool(shapes), **stats,
                  "summary": (f"FBX {version // 1000}.{version % 1000 // 100} {'ASCII' if f['ascii'] else 'binary'}"
                              f", {f['fps']:g} fps, {f['unit_m']:g} m per unit"
                              f", axes {_axes_text(axes)}"
                              ", converted to Y up metres; clips baked (linear keys kept, curves "
                              "resampled at the frame rate)")}
        if all(axes):
            source["up_axis"] = "y"  # declared, and ufbx converted it already
            source["declared_up"] = up
        _influence_warnings(stats, self.warnings)
        return Model(path=self.path, format="fbx", skeleton=skeleton, skins=skins, meshes=meshes,
                     materials=materials, clips=clips, warnings=self.warnings, source=source)

    # -- nodes --------------------------------------------------------------------------

    def _skeleton(self) -> Skeleton:
        nodes = self.meta["nodes"]
        names, parents = list(nodes["names"]), np.asarray(nodes["parents"], np.int64)
        n = len(names)
        if n == 0:
            self.fail("the file has no nodes")
        t = self.array("node_t", (3,), np.float64)
        r = self.array("node_r", (4,), np.float64)
        s = self.array("node_s", (3,), np.float64)
        if not len(t) == len(r) == len(s) == len(parents) == n:
            self.fail("node arrays of different lengths")
        if np.any((parents < -1) | (parents >= n)):
            self.fail("a node's parent does not exist")
        # ufbx's synthetic scene root (unnamed, identity: the axis and unit conversion went into the
        # geometry and its children) is no joint: a bone figure would draw a bone from it to the hips.
        synthetic = (parents < 0) & np.array([not nm for nm in names]) \
            & np.all(np.abs(t) < 1e-12, axis=1) & np.all(np.abs(s - 1) < 1e-12, axis=1) \
            & np.all(np.abs(np.abs(r) - [0, 0, 0, 1]) < 1e-12, axis=1)
        parents = np.where((parents >= 0) & synthetic[np.maximum(parents, 0)], -1, parents)
        order = _topological(parents)
        if order is None:
            self.fail("node cycle in the hierarchy")
        if not synthetic.all():
            order = order[~synthetic[order]]
        self.joint_of = np.full(n, -1, np.int64)
        self.joint_of[order] = np.arange(len(order))
        new_parents = np.where(parents[order] >= 0, self.joint_of[np.maximum(parents[order], 0)], -1)
        r = r / np.maximum(np.linalg.norm(r, axis=1, keepdims=True), 1e-12)
        seen: dict[str, int] = {}
        unique = []
        for i in order:  # load time: one pass over the node names
            name = names[i] or ("RootNode" if parents[i] < 0 else f"node{i}")
            k = seen.get(name, 0)
            seen[name] = k + 1
            unique.append(name if k == 0 else f"{name}.{k + 1}")
        if any(m != 0 for m in nodes.get("inherit", [])):
            self.warnings.append("some nodes do not inherit their parent's scale in the usual way; "
                                 "ufbx compensated where it could")
        file_rank = np.argsort(np.argsort(order))  # the joints' order in the file, 0..J-1
        return Skeleton(names=tuple(unique), parents=new_parents.astype(np.int32), rest_translation=t[order],
                        rest_rotation=r[order], rest_scale=s[order], source_index=file_rank.astype(np.int32))

    def joint(self, node: int, what: str) -> int:
        """The joint of FBX node ``node``, for a mesh, a bone or an animation."""
        if not 0 <= node < len(self.joint_of) or self.joint_of[node] < 0:
            self.fail(f"{what} refers to node {node}, which is not in the hierarchy")
        return int(self.joint_of[node])

    # -- materials ----------------------------------------------------------------------

    def _materials(self) -> list[Material]:
        images = [self._texture(i, t) for i, t in enumerate(self.meta.get("textures", []))]
        out = []
        for i, m in enumerate(self.meta.get("materials", [])):
            color = np.clip(np.nan_to_num(np.asarray(m["color"], np.float64)[:4]), 0.0, 1.0)
            tex = m.get("texture")
            out.append(Material(name=m.get("name") or f"material{i}", base_color_factor=tuple(map(float, color)),
                                base_color_texture=images[tex] if tex is not None and tex < len(images) else None))
        return out

    def _texture(self, index: int, tex: dict):
        from .files import resolve_inside
        from .images import decode_image

        label = tex.get("name") or f"texture {index}"
        try:
            if tex.get("content"):
                data = self.array(tex["content"]).tobytes()
            else:
                data = read_file(self._find_texture(tex, resolve_inside), self.path)
            return decode_image(data)
        except ModelError as e:
            self.warnings.append(f"texture {label!r} not loaded: {e.problem}; drawn untextured")
        except ValueError as e:
            self.warnings.append(f"texture {label!r} could not be decoded ({e}); drawn untextured")
        return None

    def _find_texture(self, tex: dict, resolve_inside) -> Path:
        """The relative path inside the model's folder, else a file of the same name beside the model."""
        rel = tex.get("relative", "").replace("\\", "/")
        try:
            target = resolve_inside(self.path, rel, "texture")
            if target.is_file():
                return target
        except ModelError:
            pass
        base = rel.rsplit("/", 1)[-1] or tex.get("absolute", "").replace("\\", "/").rsplit("/", 1)[-1]
        if base:
            for p in self.path.resolve().parent.iterdir():
                if p.name.lower() == base.lower() and p.is_file():
                    return p
        raise ModelError(self.path, f"{base or rel!r} is not in the model's folder")

    # -- meshes -------------------------------------------------------------------------

    def _meshes(self, material_count: int):
        meshes, skins, shapes = [], [], []
        stats = {"max_influences": 0, "reduced_vertices": 0, "renormalized_vertices": 0, "unweighted_vertices": 0}
        for k, info in enumerate(self.meta.get("meshes", [])):
            built = MeshBuilder(self, k, info, material_count).build()
            if built is None:
                continue
            prims, corner_vertex = built
            skin_index = None
            if "skin" in info:
                prims, skin = self._skin(k, info, prims, corner_vertex, stats)
                if skin is not None:
                    skins.append(skin)
                    skin_index = len(skins) - 1
            for b, bs in enumerate(info.get("blend_shapes", [])):
                shapes.append({"mesh": info["name"], "name": bs["name"], "weight": bs["weight"],
                               "vertices": self.array(f"m{k}_bs{b}_v").astype(np.int64),
                               "offsets": self.array(f"m{k}_bs{b}_p", (3,), np.float64)})
            for node in info["nodes"]:
                meshes.append(SkinnedMesh(name=info["name"] or f"mesh{k}", node=self.joint(node, "a mesh"),
                                          primitives=tuple(prims), skin=skin_index, source_node=int(node)))
        return meshes, skins, stats, shapes

    def _skin(self, k: int, info: dict, prims, corner_vertex, stats):
        bones = np.asarray(info["skin"]["bones"], np.int64)
        if not len(bones):
            return prims, None
        joints = np.array([self.joint(int(b), f"mesh {info['name']!r}: a skin cluster") for b in bones], np.int64)
        v = self.array(f"m{k}_skin_v").astype(np.int64)
        w = self.array(f"m{k}_skin_w", (), np.float64)
        c = self.array(f"m{k}_skin_c").astype(np.int64)
        ibm = self.array(f"m{k}_skin_ibm", (4, 4), np.float64)
        nv = len(self.array(f"m{k}_pos", (3,)))
        if not len(v) == len(w) == len(c) or len(ibm) != len(bones):
            self.fail(f"mesh {info['name']!r}: skin arrays of different lengths")
        if len(v) and (v.min() < 0 or v.max() >= nv or c.min() < 0 or c.max() >= len(bones)):
            self.fail(f"mesh {info['name']!r}: a skin weight names a vertex or cluster that does not exist")
        if np.any(w < 0):
            self.fail(f"mesh {info['name']!r} has negative skin weights")
        mesh_node = self.joint(info["nodes"][0], "a mesh")
        dense_j, dense_w = _dense_influences(v, c, w, nv)
        nonzero = (dense_w > 0).sum(1)
        empty = nonzero == 0
        if np.any(empty):  # unweighted vertices stay with the mesh's node, rigidly
            slot = len(joints)
            joints = np.append(joints, mesh_node)
            ibm = np.concatenate([ibm, np.eye(4)[None]])
            dense_j[empty, 0], dense_w[empty, 0] = slot, 1.0
        # the 4-influence rule once per FBX vertex (fewer than the split vertices), then per primitive
        j4, w4, _, _ = geometry.top4_normalized(dense_j, dense_w)
        off = (np.abs(dense_w.sum(axis=1) - 1.0) > 1e-3) & ~empty
        j4, w4 = j4.astype(np.uint16), w4.astype(np.float32)
        out = []
        for prim, cv in zip(prims, corner_vertex, strict=True):
            stats["max_influences"] = max(stats["max_influences"], int(nonzero[cv].max(initial=0)))
            stats["reduced_vertices"] += int((nonzero[cv] > 4).sum())
            stats["renormalized_vertices"] += int(off[cv].sum())
            stats["unweighted_vertices"] += int(empty[cv].sum())
            out.append(Primitive(**{**prim.__dict__, "joints": read_only(j4[cv]), "weights": read_only(w4[cv])}))
        skin = Skin(name=info["skin"].get("name") or info["name"], joints=joints.astype(np.int32), inverse_bind=ibm)
        return out, skin

    # -- animation ----------------------------------------------------------------------

    def _clips(self):
        kept = []  # (name, channels, morph) of the stacks that animate something
        for i, c in enumerate(self.meta.get("clips", [])):
            channels = []
            for path, name, width in (("t", "translation", 3), ("r", "rotation", 4), ("s", "scale", 3)):
                rows = self.array(f"c{i}_{path}", (1 + width,), np.float64)
                targets = self.array(f"c{i}_{path}_targets").astype(np.int64)
                counts = self.array(f"c{i}_{path}_counts").astype(np.int64)
                if len(targets) != len(counts) or counts.sum() != len(rows) or np.any(counts < 0):
                    self.fail(f"animation {c['name']!r}: key arrays of different lengths")
                joints = [self.joint(int(t), f"animation {c['name']!r}") for t in targets]
                starts = np.concatenate([[0], np.cumsum(counts)])
                for j, a, b in zip(joints, starts[:-1], starts[1:], strict=True):  # one per animated node
                    if b == a:
                        continue
                    times, values = _strictly_increasing(rows[a:b, 0], rows[a:b, 1:])
                    channels.append(Channel(j, name, "LINEAR", times, values))
            morph = self._morph_channels(i)
            if not channels and not morph:
                self.warnings.append(f"animation stack {c['name']!r} animates nothing; skipped")
                continue
            kept.append((c["name"] or f"take{i}", channels, morph))
        names = unique_names(name for name, _, _ in kept)  # repeated stack names: the later renamed, linearly
        return [build_clip(name, channels, morph) for name, (_, channels, morph) in zip(names, kept, strict=True)]

    def _morph_channels(self, i: int) -> list[MorphChannel]:
        """Per mesh node with animated blend channels, one weights channel (K, W) over all its shapes."""
        if f"c{i}_w" not in self.arrays:
            return []
        rows = self.array(f"c{i}_w", (2,), np.float64)
        ids = self.array(f"c{i}_w_elements").astype(np.int64)
        counts = self.array(f"c{i}_w_counts").astype(np.int64)
        if len(ids) != len(counts) or counts.sum() != len(rows) or np.any(counts < 1):
            self.fail("blend shape weight keys of different lengths")
        starts = np.concatenate([[0], np.cumsum(counts)])
        keys = {int(e): (rows[a:b, 0], rows[a:b, 1] / 100.0) for e, a, b in zip(ids, starts[:-1], starts[1:],
                                                                             strict=True)}
        out = []
        for info in self.meta.get("meshes", []):
            shapes = info.get("blend_shapes", [])
            animated = [keys.get(s.get("element")) for s in shapes]
            if not any(a is not None for a in animated):
                continue
            times = np.unique(np.concatenate([a[0] for a in animated if a is not None]))
            # every shape of the mesh on the union of the key times (linear, as the keys are)
            weights = np.stack([np.interp(times, *a) if a is not None else np.full(len(times), s["weight"] / 100.0)
                                for a, s in zip(animated, shapes, strict=True)], axis=1)
            for node in info["nodes"]:
                out.append(MorphChannel(self.joint(node, "a blend shape"), "LINEAR", times, weights))
        return out


def _axes_text(axes: list) -> str:
    if not all(axes):
        return "not declared"
    return f"declared (right {axes[0]}, up {axes[1]}, front {axes[2]})"


def _what(name: str) -> str:
    return {"node_t": "a node translation", "node_r": "a node rotation", "node_s": "a node scale"}.get(
        name, f"FBX data {name}")


def _topological(parents: np.ndarray) -> np.ndarray | None:
    """Nodes ordered parents first (depth first, file order among siblings); None on a cycle."""
    n = len(parents)
    children: list[list[int]] = [[] for _ in range(n)]
    for i, p in enumerate(parents):  # load time only
        if p >= 0:
            children[p].append(i)
    order, stack = [], [i for i in range(n - 1, -1, -1) if parents[i] < 0]
    while stack:
        i = stack.pop()
        order.append(i)
        stack.extend(reversed(children[i]))
    return np.asarray(order, np.int64) if len(order) == n else None


def _dense_influences(v: np.ndarray, c: np.ndarray, w: np.ndarray, nv: int):
    """(vertex, cluster, weight) triples as dense (V, width) joint slots and weights, largest first."""
    keep = w > 0
    v, c, w = v[keep], c[keep], w[keep]
    order = np.lexsort((-w, v))
    v, c, w = v[order], c[order], w[order]
    rank = np.arange(len(v)) - np.searchsorted(v, v)
    width = max(int(rank.max()) + 1 if len(rank) else 1, 1)
    dense_j = np.zeros((nv, width), np.int64)
    dense_w = np.zeros((nv, width))
    dense_j[v, rank], dense_w[v, rank] = c, w
    return dense_j, dense_w


def _strictly_increasing(times: np.ndarray, values: np.ndarray):
    keep = np.concatenate([[True], np.diff(times) > 0])
    if not np.all(np.diff(times) >= 0):
        order = np.argsort(times, kind="stable")
        times, values = times[order], values[order]
        keep = np.concatenate([[True], np.diff(times) > 0])
    return times[keep], values[keep]


def _influence_warnings(stats: dict, warnings: list[str]):
    if stats["reduced_vertices"]:
        warnings.append(f"{stats['reduced_vertices']} vertices had more than 4 influences; "
                        "kept the 4 largest, renormalised")
    if stats["renormalized_vertices"]:
        warnings.append(f"{stats['renormalized_vertices']} vertices had weights not summing to 1; renormalised")
    if stats["unweighted_vertices"]:
        warnings.append(f"{stats['unweighted_vertices']} skinned vertices had no weight; "
                        "they follow their mesh's node")

