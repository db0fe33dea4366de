"""A small glTF 2.0 writer on top of pygltflib: numpy arrays in, .glb / .gltf out.

Used by the bundled character's build script and by tests that need
hand-made files (strided, sparse, normalized accessors; broken files).
"""

from __future__ import annotations

import base64
from pathlib import Path

import numpy as np
import pygltflib as g

COMPONENT = {np.dtype(np.int8): g.BYTE, np.dtype(np.uint8): g.UNSIGNED_BYTE,
             np.dtype(np.int16): g.SHORT, np.dtype(np.uint16): g.UNSIGNED_SHORT,
             np.dtype(np.uint32): g.UNSIGNED_INT, np.dtype(np.float32): g.FLOAT}
TYPES = {1: g.SCALAR, 2: g.VEC2, 3: g.VEC3, 4: g.VEC4, 16: g.MAT4}


class GltfWriter:
    def __init__(self):
        self.doc = g.GLTF2(asset=g.Asset(generator="viewer gltf_writer", version="2.0"))
        self.blob = bytearray()

    # -- raw data -----------------------------------------------------------------

    def buffer_view(self, data: bytes, stride: int | None = None, target: int | None = None) -> int:
        while len(self.blob) % 4:
            self.blob.append(0)
        self.doc.bufferViews.append(g.BufferView(buffer=0, byteOffset=len(self.blob),
                                                 byteLength=len(data), byteStride=stride,
                                                 target=target))
        self.blob.extend(data)
        return len(self.doc.bufferViews) - 1

    def accessor(self, array, normalized: bool = False, matrix: bool = False,
                 min_max: bool = False, target: int | None = None) -> int:
        """Add ``array`` (count, width) or (count,) as an accessor; MAT4 when ``matrix``.

        Matrices are given as (count, 4, 4) column-vector matrices and stored column-major.
        """
        a = np.asarray(array)
        if matrix:
            a = np.swapaxes(a, -1, -2).reshape(len(a), 16)
        a = np.ascontiguousarray(a.reshape(len(a), -1))
        view = self.buffer_view(a.tobytes(), target=target)
        acc = g.Accessor(bufferView=view, componentType=COMPONENT[a.dtype], count=len(a),
                         type=TYPES[a.shape[1]] if not matrix else g.MAT4, normalized=normalized or None)
        if min_max:
            acc.min = a.min(axis=0).astype(float).tolist()
            acc.max = a.max(axis=0).astype(float).tolist()
        self.doc.accessors.append(acc)
        return len(self.doc.accessors) - 1

    # -- scene --------------------------------------------------------------------

    def node(self, name: str | None = None, **fields) -> int:
        self.doc.nodes.append(g.Node(name=name, **fields))
        return len(self.doc.nodes) - 1

    def scene(self, roots: list[int]):
        self.doc.scenes.append(g.Scene(nodes=roots))
        self.doc.scene = 0

    def mesh(self, primitives: list[dict], name: str | None = None, weights: list[float] | None = None,
             target_names: list[str] | None = None) -> int:
        """A mesh of primitives ({"attributes", "indices", "material", "mode", "targets": [{"POSITION": ...}]}),
        with default morph ``weights`` and ``target_names`` (extras.targetNames, as three.js reads them)."""
        prims = []
        for p in primitives:
            attrs = g.Attributes(**p["attributes"])
            targets = [g.Attributes(**t) for t in p["targets"]] if p.get("targets") else None
            prims.append(g.Primitive(attributes=attrs, indices=p.get("indices"), material=p.get("material"),
                                     mode=p.get("mode", 4), targets=targets))
        extras = {"targetNames": list(target_names)} if target_names else {}
        self.doc.meshes.append(g.Mesh(primitives=prims, name=name, weights=weights, extras=extras))
        return len(self.doc.meshes) - 1

    def skin(self, joints: list[int], inverse_bind: np.ndarray | None, name: str | None = None) -> int:
        ibm = None if inverse_bind is None else self.accessor(
            np.asarray(inverse_bind, np.float32), matrix=True)
        self.doc.skins.append(g.Skin(joints=joints, inverseBindMatrices=ibm, name=name))
        return len(self.doc.skins) - 1

    def material(self, name: str, base_color=(1, 1, 1, 1), texture_png: bytes | None = None,
                 normal_png: bytes | None = None) -> int:
        pbr = g.PbrMetallicRoughness(baseColorFactor=list(map(float, base_color)),
                                     metallicFactor=0.0, roughnessFactor=0.8)
        if texture_png is not None:
            pbr.baseColorTexture = g.TextureInfo(index=self._texture(texture_png))
        mat = g.Material(name=name, pbrMetallicRoughness=pbr)
        if normal_png is not None:
            mat.normalTexture = g.NormalMaterialTexture(index=self._texture(normal_png))
        self.doc.materials.append(mat)
        return len(self.doc.materials) - 1

    def _texture(self, png: bytes) -> int:
        view = self.buffer_view(png)
        self.doc.images.append(g.Image(bufferView=view, mimeType="image/png"))
        self.doc.samplers.append(g.Sampler(magFilter=g.LINEAR, minFilter=g.LINEAR))
        self.doc.textures.append(g.Texture(source=len(self.doc.images) - 1, sampler=len(self.doc.samplers) - 1))
        return len(self.doc.textures) - 1

    def animation(self, name: str, channels: list[tuple[int, str, np.ndarray, np.ndarray, str]]) -> int:
        """channels: (node, path, times (K,), values (K, D) or (K*3, D) cubic, interpolation)."""
        anim = g.Animation(name=name)
        for node, path, times, values, interp in channels:
            inp = self.accessor(np.asarray(times, np.float32), min_max=True)
            out = self.accessor(np.asarray(values, np.float32))
            anim.samplers.append(g.AnimationSampler(input=inp, output=out, interpolation=interp))
            anim.channels.append(g.AnimationChannel(
                sampler=len(anim.samplers) - 1, target=g.AnimationChannelTarget(node=node, path=path)))
        self.doc.animations.append(anim)
        return len(self.doc.animations) - 1

    # -- output -------------------------------------------------------------------

    def _finish(self, uri: str | None):
        self.doc.buffers = [g.Buffer(byteLength=len(self.blob), uri=uri)]

    def glb_bytes(self) -> bytes:
        self._finish(None)
        self.doc.set_binary_blob(bytes(self.blob))
        return b"".join(self.doc.save_to_bytes())

    def save_glb(self, path: str | Path):
        Path(path).write_bytes(self.glb_bytes())

    def save_gltf(self, path: str | Path, embed: bool = True, bin_name: str | None = None):
        """Write .gltf JSON with the buffer as a data: URI (embed) or a .bin file beside it."""
        path = Path(path)
        if embed:
            uri = "data:application/octet-stream;base64," + base64.b64encode(bytes(self.blob)).decode()
        else:
            uri = bin_name or path.with_suffix(".bin").name
            (path.parent / uri).write_bytes(bytes(self.blob))
        self._finish(uri)
        path.write_text(self.doc.gltf_to_json())
