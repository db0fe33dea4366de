"""An independent, deliberately naive glTF pose evaluator for cross-checking the viewer.

It shares no code with viewer/: plain json + struct reading, recursion over
nodes, per-channel scalar sampling and textbook formulas, one vertex at a time
where that is clearer. Slow and simple on purpose.
"""

from __future__ import annotations

import base64
import json
import math
import struct
from pathlib import Path

import numpy as np

FMT = {5120: "b", 5121: "B", 5122: "h", 5123: "H", 5125: "I", 5126: "f"}
SIZE = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
NORM = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}


class Reference:
    def __init__(self, path):
        path = Path(path)
        data = path.read_bytes()
        bin_chunk = None
        if data[:4] == b"glTF":
            jlen = struct.unpack("<I", data[12:16])[0]
            self.j = json.loads(data[20:20 + jlen])
            off = 20 + jlen
            if off < len(data):
                blen = struct.unpack("<I", data[off:off + 4])[0]
                bin_chunk = data[off + 8:off + 8 + blen]
        else:
            self.j = json.loads(data)
        self.buffers = []
        for b in self.j.get("buffers", []):
            uri = b.get("uri")
            if uri is None:
                self.buffers.append(bin_chunk)
            elif uri.startswith("data:"):
                self.buffers.append(base64.b64decode(uri.split(",", 1)[1]))
            else:
                self.buffers.append((path.parent / uri).read_bytes())
        self.nodes = self.j.get("nodes", [])
        self.parent = {}
        for i, n in enumerate(self.nodes):
            for c in n.get("children", []):
                self.parent[c] = i

    def accessor(self, i):
        a = self.j["accessors"][i]
        ct, n, count = a["componentType"], NCOMP[a["type"]], a["count"]
        out = [[0.0] * n for _ in range(count)]
        if "bufferView" in a:
            v = self.j["bufferViews"][a["bufferView"]]
            buf = self.buffers[v["buffer"]]
            stride = v.get("byteStride", SIZE[ct] * n)
            base = v.get("byteOffset", 0) + a.get("byteOffset", 0)
            for e in range(count):
                out[e] = list(struct.unpack_from("<" + FMT[ct] * n, buf, base + e * stride))
        if "sparse" in a:
            sp = a["sparse"]
            iv = self.j["bufferViews"][sp["indices"]["bufferView"]]
            ict = sp["indices"]["componentType"]
            vv = self.j["bufferViews"][sp["values"]["bufferView"]]
            for k in range(sp["count"]):
                idx = struct.unpack_from("<" + FMT[ict], self.buffers[iv["buffer"]],
                                         iv.get("byteOffset", 0) + sp["indices"].get("byteOffset", 0)
                                         + k * SIZE[ict])[0]
                out[idx] = list(struct.unpack_from(
                    "<" + FMT[ct] * n, self.buffers[vv["buffer"]],
                    vv.get("byteOffset", 0) + sp["values"].get("byteOffset", 0) + k * SIZE[ct] * n))
        if a.get("normalized") and ct != 5126:
            out = [[max(c / NORM[ct], -1.0) for c in e] for e in out]
        return np.array(out, dtype=np.float64)

    # -- TRS ----------------------------------------------------------------------

    @staticmethod
    def mat(t, r, s):
        x, y, z, w = r
        rot = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ])
        m = np.eye(4)
        m[:3, :3] = rot @ np.diag(s)
        m[:3, 3] = t
        return m

    def sample(self, anim_index, time):
        """{node: {path: value}} at time."""
        out = {}
        if anim_index is None:
            return out
        anim = self.j["animations"][anim_index]
        for ch in anim["channels"]:
            node = ch["target"].get("node")
            path = ch["target"]["path"]
            if node is None:
                continue
            smp = anim["samplers"][ch["sampler"]]
            times = self.accessor(smp["input"])[:, 0]
            vals = self.accessor(smp["output"])
            interp = smp.get("interpolation", "LINEAR")
            if path == "weights":  # one scalar per target per key (times 3 for CUBICSPLINE)
                vals = vals.reshape(len(times) * (3 if interp == "CUBICSPLINE" else 1), -1)
            out.setdefault(node, {})[path] = self._interp(times, vals, interp, path, time)
        return out

    def _interp(self, times, vals, interp, path, t):
        cubic = interp == "CUBICSPLINE"
        value = (lambda k: vals[3 * k + 1]) if cubic else (lambda k: vals[k])
        if t <= times[0]:
            return value(0)
        if t >= times[-1]:
            return value(len(times) - 1)
        k = 0
        while times[k + 1] <= t:
            k += 1
        t0, t1 = times[k], times[k + 1]
        u = (t - t0) / (t1 - t0)
        if interp == "STEP":
            return value(k)
        if interp == "LINEAR":
            a, b = value(k), value(k + 1)
            if path != "rotation":
                return a * (1 - u) + b * u
            a = a / np.linalg.norm(a)
            b = b / np.linalg.norm(b)
            d = float(np.dot(a, b))
            if d < 0:
                b, d = -b, -d
            if d > 0.9999999:
                r = a * (1 - u) + b * u
                return r / np.linalg.norm(r)
            th = math.acos(min(d, 1.0))
            return (math.sin((1 - u) * th) * a + math.sin(u * th) * b) / math.sin(th)
        dt = t1 - t0
        p0, m0 = vals[3 * k + 1], vals[3 * k + 2] * dt
        p1, m1 = vals[3 * (k + 1) + 1], vals[3 * (k + 1)] * dt
        r = ((2 * u**3 - 3 * u**2 + 1) * p0 + (u**3 - 2 * u**2 + u) * m0
             + (-2 * u**3 + 3 * u**2) * p1 + (u**3 - u**2) * m1)
        return r / np.linalg.norm(r) if path == "rotation" else r

    def local(self, i, anim):
        n = self.nodes[i]
        a = anim.get(i, {})
        if "matrix" in n and not a:
            return np.array(n["matrix"], dtype=np.float64).reshape(4, 4).T
        t = a.get("translation", n.get("translation", [0, 0, 0]))
        r = a.get("rotation", n.get("rotation", [0, 0, 0, 1]))
        s = a.get("scale", n.get("scale", [1, 1, 1]))
        r = np.asarray(r, float) / np.linalg.norm(r)
        return self.mat(np.asarray(t, float), r, np.asarray(s, float))

    def world(self, i, anim):
        m = self.local(i, anim)
        while i in self.parent:
            i = self.parent[i]
            m = self.local(i, anim) @ m
        return m

    def skinned_positions(self, anim_index, time):
        """World positions of every skinned primitive, by node then primitive order."""
        anim = self.sample(anim_index, time)
        result = []
        for node in self.nodes:
            if "mesh" not in node or "skin" not in node:
                continue
            skin = self.j["skins"][node["skin"]]
            joints = skin["joints"]
            if "inverseBindMatrices" in skin:
                ibm = self.accessor(skin["inverseBindMatrices"]).reshape(-1, 4, 4).transpose(0, 2, 1)
            else:
                ibm = np.tile(np.eye(4), (len(joints), 1, 1))
            pal = [self.world(j, anim) @ ibm[k] for k, j in enumerate(joints)]
            for prim in self.j["meshes"][node["mesh"]]["primitives"]:
                attr = prim["attributes"]
                pos = self.accessor(attr["POSITION"])
                js = self.accessor(attr["JOINTS_0"]).astype(int)
                ws = self.accessor(attr["WEIGHTS_0"])
                for v in range(len(pos)):
                    wsum = ws[v].sum()
                    m = sum(ws[v][c] / wsum * pal[js[v][c]] for c in range(4) if ws[v][c] > 0)
                    result.append((m @ np.append(pos[v], 1.0))[:3])
        return np.array(result)

    # -- morph targets -------------------------------------------------------------

    def weights(self, i, anim):
        """Node i's morph weights: animated, else the node's, else its mesh's, else zeros."""
        mesh = self.j["meshes"][self.nodes[i]["mesh"]]
        count = len(mesh["primitives"][0].get("targets", []))
        if "weights" in anim.get(i, {}):
            return list(anim[i]["weights"])
        return list(self.nodes[i].get("weights", mesh.get("weights", [0.0] * count)))

    def morphed(self, prim, weights):
        """POSITION plus each target's weighted POSITION delta, one target at a time."""
        pos = self.accessor(prim["attributes"]["POSITION"])
        for w, target in zip(weights, prim.get("targets", []), strict=False):
            if "POSITION" in target and w != 0:
                pos = pos + w * self.accessor(target["POSITION"])
        return pos

    def posed_positions(self, anim_index, time, overrides=None):
        """World positions of every primitive of every node with a skin or morph targets (by node,
        then primitive): morphed, then skinned with every JOINTS_n / WEIGHTS_n set (no reduction).
        ``overrides``: {node: {target: weight}} set by hand after the animation."""
        anim = self.sample(anim_index, time)
        result = []
        for i, node in enumerate(self.nodes):
            if "mesh" not in node:
                continue
            prims = self.j["meshes"][node["mesh"]]["primitives"]
            if "skin" not in node and not prims[0].get("targets"):
                continue
            weights = self.weights(i, anim) if prims[0].get("targets") else []
            for t, w in (overrides or {}).get(i, {}).items():
                weights[t] = w
            for prim in prims:
                pos = self.morphed(prim, weights)
                if "skin" not in node:
                    m = self.world(i, anim)
                    result += [(m @ np.append(p, 1.0))[:3] for p in pos]
                    continue
                pal = self._palette(node["skin"], anim)
                influences = self._influences(prim["attributes"])
                for v in range(len(pos)):
                    js, ws = influences[0][v], influences[1][v]
                    m = sum(ws[c] / ws.sum() * pal[js[c]] for c in range(len(ws)) if ws[c] > 0)
                    result.append((m @ np.append(pos[v], 1.0))[:3])
        return np.array(result)

    def _palette(self, skin_index, anim):
        skin = self.j["skins"][skin_index]
        joints = skin["joints"]
        if "inverseBindMatrices" in skin:
            ibm = self.accessor(skin["inverseBindMatrices"]).reshape(-1, 4, 4).transpose(0, 2, 1)
        else:
            ibm = np.tile(np.eye(4), (len(joints), 1, 1))
        return [self.world(j, anim) @ ibm[k] for k, j in enumerate(joints)]

    def _influences(self, attr):
        js, ws, n = [], [], 0
        while f"JOINTS_{n}" in attr:
            js.append(self.accessor(attr[f"JOINTS_{n}"]).astype(int))
            ws.append(self.accessor(attr[f"WEIGHTS_{n}"]))
            n += 1
        return np.concatenate(js, axis=1), np.concatenate(ws, axis=1)
