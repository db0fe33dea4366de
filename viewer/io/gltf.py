"""glTF 2.0 (.gltf / .glb) into the runtime model.

Spec rules implemented literally: every node becomes a skeleton joint (so
joints outside the scene and non-joint nodes inside a joint hierarchy just
work), a skinned mesh ignores its node's transform, skins without
inverseBindMatrices use identities, CUBICSPLINE outputs hold (in, value, out)
triples. All validation happens here; the runtime trusts what it gets.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..anim import quat
from ..anim.clip import Channel, Clip, MorphChannel, build_clip
from ..anim.mesh import Primitive, Skin, SkinnedMesh
from ..anim.skeleton import Skeleton
from ..anim.transform import compose, decompose
from ..errors import ModelError
from ..model import Material, Model
from . import geometry
from .budget import Budget
from .gltf_accessors import AccessorReader
from .gltf_document import Document, read_document, read_uri
from .reader_common import InfluenceStats, f32, read_only, unique_names

MODES = {0: "POINTS", 1: "LINES", 2: "LINE_LOOP", 3: "LINE_STRIP", 4: "TRIANGLES",
         5: "TRIANGLE_STRIP", 6: "TRIANGLE_FAN"}
INTERPOLATIONS = ("STEP", "LINEAR", "CUBICSPLINE")


def load_gltf(path: str | Path) -> Model:
    budget = Budget(Path(path))
    return _Builder(read_document(path, budget), budget).build()


def _matrix_from_list(values) -> np.ndarray:
    # glTF stores matrices column-major.
    return np.asarray(values, dtype=np.float64).reshape(4, 4).T


class _Builder:
    def __init__(self, doc: Document, budget: Budget):
        self.doc = doc
        self.g = doc.gltf
        self.path = doc.path
        self.budget = budget
        self.acc = AccessorReader(doc, budget)
        self._images: dict[int, np.ndarray | None] = {}
        self._mesh_primitives: dict[tuple[int, int], list[Primitive]] = {}
        self.warnings: list[str] = []
        self._warned: set[str] = set()
        self.nodes = self.g.nodes or []

    def fail(self, problem: str):
        raise ModelError(self.path, problem)

    def warn_once(self, key: str, text: str):
        if key not in self._warned:
            self._warned.add(key)
            self.warnings.append(text)

    def build(self) -> Model:
        order, parents_doc = self._node_order()
        self.order = order  # skeleton position -> document node index
        self.joint_of = np.empty(len(self.nodes), np.int32)  # document index -> skeleton position
        self.joint_of[order] = np.arange(len(order), dtype=np.int32)
        skeleton = self._skeleton(order, parents_doc)
        scene_nodes = self._scene_nodes(parents_doc)
        skins = [self._skin(i, s) for i, s in enumerate(self.g.skins or [])]
        materials = [self._material(i, m) for i, m in enumerate(self.g.materials or [])]
        self.influence_stats = InfluenceStats()
        meshes = self._meshes(skins, scene_nodes, len(materials))
        clips = self._clips()
        self.warnings.extend(self.influence_stats.warnings())
        scenes = self.g.scenes or []
        source = {
            "scenes": [{"name": s.name or f"scene{i}", "root_nodes": list(s.nodes or [])}
                       for i, s in enumerate(scenes)],
            "default_scene": self._default_scene_index(),
            "node_count": len(self.nodes),
            "mesh_count": len(self.g.meshes or []),
            "morph_targets": any(p.targets for m in (self.g.meshes or []) for p in (m.primitives or [])),
            **self.influence_stats.as_dict(),
        }
        return Model(path=self.path, format="glb" if self.doc.is_glb else "gltf", skeleton=skeleton,
                     skins=skins, meshes=meshes, materials=materials, clips=clips,
                     warnings=self.warnings, source=source)

    # -- nodes --------------------------------------------------------------------

    def _node_order(self) -> tuple[np.ndarray, np.ndarray]:
        n = len(self.nodes)
        parent = np.full(n, -1, np.int64)
        for i, node in enumerate(self.nodes):
            for c in node.children or []:
                if not isinstance(c, int) or not 0 <= c < n:
                    self.fail(f"node {i} has child {c!r}, which does not exist")
                if c == i:
                    self.fail(f"node cycle: node {i} is its own child")
                if parent[c] >= 0:
                    self.fail(f"node {c} has two parents (nodes {parent[c]} and {i})")
                parent[c] = i
        # Depth-first from the roots in document order: parents before children.
        order, stack = [], [i for i in range(n - 1, -1, -1) if parent[i] < 0]
        seen = np.zeros(n, bool)
        while stack:
            i = stack.pop()
            seen[i] = True
            order.append(i)
            stack.extend(reversed(self.nodes[i].children or []))
        if len(order) < n:
            stuck = int(np.flatnonzero(~seen)[0])
            self.fail(f"node cycle: node {stuck} is its own ancestor")
        return np.asarray(order, np.int64), parent

    def _skeleton(self, order: np.ndarray, parent_doc: np.ndarray) -> Skeleton:
        n = len(order)
        t = np.zeros((n, 3))
        r = np.tile(quat.IDENTITY, (n, 1))
        s = np.ones((n, 3))
        fixed_idx, fixed_mat, names = [], [], []
        for j, i in enumerate(order):
            node = self.nodes[i]
            names.append(node.name or f"node{i}")
            if node.matrix is not None:
                m = self._vector(node.matrix, 16, f"node {i} matrix")
                mat = _matrix_from_list(m)
                t[j], r[j], s[j] = decompose(mat)
                if not np.allclose(compose(t[j], r[j], s[j]), mat, atol=1e-6):
                    fixed_idx.append(j)  # shear: keep the exact matrix
                    fixed_mat.append(mat)
                continue
            if node.translation is not None:
                t[j] = self._vector(node.translation, 3, f"node {i} translation")
            if node.rotation is not None:
                q = self._vector(node.rotation, 4, f"node {i} rotation")
                if np.linalg.norm(q) < 1e-8:
                    self.fail(f"node {i} rotation is a zero quaternion")
                r[j] = q / np.linalg.norm(q)
            if node.scale is not None:
                s[j] = self._vector(node.scale, 3, f"node {i} scale")
        parents = np.where(parent_doc[order] >= 0, 0, -1).astype(np.int32)
        has = parent_doc[order] >= 0
        parents[has] = self.joint_of[parent_doc[order][has]]
        return Skeleton(
            names=tuple(names), parents=parents, rest_translation=t, rest_rotation=r, rest_scale=s,
            fixed_local_index=np.asarray(fixed_idx, np.int32),
            fixed_local_matrix=np.asarray(fixed_mat, np.float64).reshape(-1, 4, 4),
            source_index=order.astype(np.int32),
        )

    def _vector(self, values, length: int, what: str) -> np.ndarray:
        try:
            v = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError):
            self.fail(f"{what} is not a list of numbers")
        if v.shape != (length,):
            self.fail(f"{what} has {v.size} numbers, expected {length}")
        if not np.all(np.isfinite(v)):
            self.fail(f"{what} contains NaN or infinite values")
        return v

    def _default_scene_index(self) -> int | None:
        scenes = self.g.scenes or []
        if not scenes:
            return None
        s = self.g.scene if self.g.scene is not None else 0
        if not isinstance(s, int) or not 0 <= s < len(scenes):
            self.fail(f"default scene {s!r} does not exist")
        return s

    def _scene_nodes(self, parent_doc: np.ndarray) -> np.ndarray:
        """Boolean (nodes,) mask of the nodes the default scene draws."""
        n = len(self.nodes)
        si = self._default_scene_index()
        if si is None:
            roots = [i for i in range(n) if parent_doc[i] < 0]
        else:
            roots = list(self.g.scenes[si].nodes or [])
        in_scene = np.zeros(n, bool)
        for r in roots:
            if not isinstance(r, int) or not 0 <= r < n:
                self.fail(f"scene {si} lists node {r!r}, which does not exist")
            in_scene[r] = True
        for i in self.order:  # parents come first
            if parent_doc[i] >= 0 and in_scene[parent_doc[i]]:
                in_scene[i] = True
        return in_scene

    # -- skins --------------------------------------------------------------------

    def _skin(self, index: int, skin) -> Skin:
        joints = list(skin.joints or [])
        if not joints:
            self.fail(f"skin {index} has no joints")
        for j in joints:
            if not isinstance(j, int) or not 0 <= j < len(self.nodes):
                self.fail(f"skin {index} names joint node {j!r}, which does not exist")
        if skin.inverseBindMatrices is None:
            ibm = np.tile(np.eye(4), (len(joints), 1, 1))
        else:
            what = f"skin {index} inverseBindMatrices"
            a = self.acc.read(skin.inverseBindMatrices, what=what)
            if a.shape[1:] != (4, 4):
                self.fail(f"{what}: accessor {skin.inverseBindMatrices} is not MAT4")
            if len(a) < len(joints):
                self.fail(f"{what}: {len(a)} matrices for {len(joints)} joints")
            ibm = a[: len(joints)].astype(np.float64)
        return Skin(name=skin.name or f"skin{index}",
                    joints=self.joint_of[np.asarray(joints)].astype(np.int32),
                    inverse_bind=ibm)

    # -- materials ----------------------------------------------------------------

    def _material(self, index: int, mat) -> Material:
        pbr = mat.pbrMetallicRoughness
        factor = (1.0, 1.0, 1.0, 1.0)
        texture = None
        if pbr is not None:
            if pbr.baseColorFactor is not None:
                factor = tuple(self._vector(pbr.baseColorFactor, 4, f"material {index} baseColorFactor"))
            if pbr.baseColorTexture is not None:
                texture = self._texture_image(pbr.baseColorTexture.index, f"material {index}")
        return Material(name=mat.name or f"material{index}", base_color_factor=factor,
                        base_color_texture=texture, double_sided=bool(mat.doubleSided))

    def _texture_image(self, tex_index, what: str) -> np.ndarray | None:
        """RGBA uint8 image of a texture; a broken image is a warning, not a failure."""
        textures = self.g.textures or []
        if not isinstance(tex_index, int) or not 0 <= tex_index < len(textures):
            self.fail(f"{what} uses texture {tex_index!r}, which does not exist")
        src = textures[tex_index].source
        images = self.g.images or []
        if src is None:
            return None
        if not isinstance(src, int) or not 0 <= src < len(images):
            self.fail(f"texture {tex_index} uses image {src!r}, which does not exist")
        if src not in self._images:  # decoded once, however many textures and materials share it
            self._images[src] = self._decode_image(src, images[src])
        return self._images[src]

    def _decode_image(self, src: int, img) -> np.ndarray | None:
        from .images import decode_image

        try:
            if img.uri is not None:
                data = read_uri(self.path, self.g, img.uri, f"image {src}")
                if not img.uri.startswith("data:"):
                    self.budget.add_input(len(data))
            elif img.bufferView is not None:
                data = self._buffer_view_bytes(img.bufferView, f"image {src}")
            else:
                raise ValueError("it has neither uri nor bufferView")
            return decode_image(data, self.budget, f"image {src}")
        except ModelError as e:  # a missing or refused image file: draw without it
            self.warnings.append(f"image {src} not loaded: {e.problem}; drawn untextured")
        except ValueError as e:
            self.warnings.append(f"image {src} could not be decoded ({e}); drawn untextured")
        return None

    def _buffer_view_bytes(self, view_index, what: str) -> bytes:
        buf, offset, length, _ = self.acc._view(what, view_index)
        return buf[offset:offset + length]

    # -- meshes -------------------------------------------------------------------

    def _meshes(self, skins: list[Skin], in_scene: np.ndarray, material_count: int):
        out = []
        meshes = self.g.meshes or []
        for i, node in enumerate(self.nodes):
            if node.mesh is None:
                continue
            if not isinstance(node.mesh, int) or not 0 <= node.mesh < len(meshes):
                self.fail(f"node {i} uses mesh {node.mesh!r}, which does not exist")
            skin_index = node.skin
            if skin_index is not None and (not isinstance(skin_index, int)
                                           or not 0 <= skin_index < len(skins)):
                self.fail(f"node {i} uses skin {skin_index!r}, which does not exist")
            mesh = meshes[node.mesh]
            joint_count = len(skins[skin_index].joints) if skin_index is not None else 0
            prims = self._primitives(node.mesh, mesh, joint_count, material_count)
            if any(p.skinned for p in prims) and skin_index is None:
                self.warn_once(f"rigid:{node.mesh}", f"mesh {node.mesh} is skinned but drawn by node {i} without a "
                                                     "skin; drawn rigidly")
                prims = self._primitives(node.mesh, mesh, joint_count, material_count, rigid=True)
            if skin_index is not None and not any(p.skinned for p in prims):
                self.warnings.append(f"node {i} has a skin but its mesh has no JOINTS_0/WEIGHTS_0; "
                                     "drawn rigidly")
                skin_index = None
            out.append(SkinnedMesh(name=mesh.name or f"mesh{node.mesh}", node=int(self.joint_of[i]),
                                   primitives=tuple(prims), skin=skin_index,
                                   in_scene=bool(in_scene[i]), source_node=i))
        return out

    def _primitives(self, mesh_index: int, mesh, joint_count: int, material_count: int,
                    rigid: bool = False) -> list[Primitive]:
        """The mesh's primitives, decoded once per (mesh, skin size) however many nodes draw it."""
        key = (mesh_index, joint_count, rigid)
        if key not in self._mesh_primitives:
            if rigid:
                prims = [dataclasses.replace(p, joints=None, weights=None)
                         for p in self._primitives(mesh_index, mesh, joint_count, material_count)]
            else:
                prims = []
                for pi, prim in enumerate(mesh.primitives or []):
                    p = self._primitive(prim, f"mesh {mesh_index} primitive {pi}", joint_count, material_count)
                    if p is not None:
                        prims.append(p)
            self._mesh_primitives[key] = prims
        return self._mesh_primitives[key]

    def _attribute(self, attrs, name: str):
        return getattr(attrs, name, None)

    def _primitive(self, prim, what: str, joint_count: int, material_count: int) -> Primitive | None:
        mode = prim.mode if prim.mode is not None else 4
        if mode not in (4, 5, 6):
            self.warnings.append(f"{what} uses mode {MODES.get(mode, mode)}; only triangles are "
                                 "drawn, skipped")
            return None
        attrs = prim.attributes
        if attrs is None:
            self.fail(f"{what} has no attributes")
        pos_index = self._attribute(attrs, "POSITION")
        if pos_index is None:
            self.fail(f"{what} has no POSITION attribute")
        positions = self._float_attr(pos_index, 3, f"{what} POSITION")
        v = len(positions)
        if prim.indices is not None:
            raw = self.acc.read(prim.indices, as_float=False, what=f"{what} indices")
            if raw.shape[1] != 1 or raw.dtype.kind not in "ui":
                self.fail(f"{what} indices accessor is not SCALAR unsigned integers")
            indices = raw[:, 0].astype(np.int64)
            if len(indices) and indices.max() >= v:
                self.fail(f"{what} index {int(indices.max())} is out of range ({v} vertices)")
        else:
            indices = np.arange(v, dtype=np.int64)
        indices = geometry.triangle_list(indices, mode)
        if len(indices) % 3:
            self.fail(f"{what} has {len(indices)} indices, not a multiple of 3")
        normal_index = self._attribute(attrs, "NORMAL")
        if normal_index is not None:
            normals = geometry.unit(self._float_attr(normal_index, 3, f"{what} NORMAL", v))
        else:
            normals = geometry.smooth_normals(positions, indices)
        texcoords = None
        if self._attribute(attrs, "TEXCOORD_0") is not None:
            texcoords = self._float_attr(attrs.TEXCOORD_0, 2, f"{what} TEXCOORD_0", v)
        colors = None
        if self._attribute(attrs, "COLOR_0") is not None:
            c = self._float_attr(attrs.COLOR_0, None, f"{what} COLOR_0", v)
            if c.shape[1] not in (3, 4):
                self.fail(f"{what} COLOR_0 must be VEC3 or VEC4")
            colors = c if c.shape[1] == 4 else np.concatenate([c, np.ones((v, 1), c.dtype)], 1)
        joints, weights = self._influences(attrs, what, v, joint_count)
        material = prim.material
        if material is not None and (not isinstance(material, int) or not 0 <= material < material_count):
            self.fail(f"{what} uses material {material!r}, which does not exist")
        return Primitive(
            positions=f32(positions), normals=f32(normals), indices=read_only(indices.astype(np.uint32)),
            texcoords=None if texcoords is None else f32(texcoords),
            colors=None if colors is None else f32(colors),
            joints=None if joints is None else read_only(joints.astype(np.uint16)),
            weights=None if weights is None else f32(weights), material=material,
        )

    def _float_attr(self, index, width, what, count=None) -> np.ndarray:
        a = self.acc.read(index, as_float=True, what=what)
        if width is not None and a.shape[1:] != (width,):
            self.fail(f"{what}: accessor {index} has {a.shape[1:]} components, expected {width}")
        if count is not None and len(a) != count:
            self.fail(f"{what}: accessor {index} has {len(a)} elements, POSITION has {count}")
        return a.astype(np.float64)

    def _influences(self, attrs, what: str, v: int, joint_count: int):
        j_parts, w_parts = [], []
        for n in range(3):
            ji, wi = self._attribute(attrs, f"JOINTS_{n}"), self._attribute(attrs, f"WEIGHTS_{n}")
            if ji is None and wi is None:
                break
            if ji is None or wi is None:
                self.fail(f"{what} has {'JOINTS' if ji is not None else 'WEIGHTS'}_{n} without its pair")
            j = self.acc.read(ji, as_float=False, what=f"{what} JOINTS_{n}")
            if j.dtype.kind not in "ui" or j.shape[1:] != (4,):
                self.fail(f"{what} JOINTS_{n} must be VEC4 unsigned integers")
            w = self._float_attr(wi, 4, f"{what} WEIGHTS_{n}", v)
            if len(j) != v:
                self.fail(f"{what} JOINTS_{n} has {len(j)} elements, POSITION has {v}")
            j = j.astype(np.int64)
            if j.min(initial=0) < 0:  # signed components (the spec says unsigned): -1 is no joint
                if np.any((j < 0) & (w > 0)):
                    self.fail(f"{what} JOINTS_{n} holds negative joint index {int(j.min())} with a weight")
                j = np.maximum(j, 0)
            j_parts.append(j)
            w_parts.append(w)
        if not j_parts:
            return None, None
        joints = np.concatenate(j_parts, axis=1)
        weights = np.concatenate(w_parts, axis=1)
        if np.any(weights < 0):
            self.fail(f"{what} has negative skin weights")
        if joint_count:
            bad = (joints >= joint_count) & (weights > 0)
            if np.any(bad):
                worst = int(joints[bad].max())
                self.fail(f"{what} joint index {worst} >= the skin's joint count {joint_count}")
        joints = np.where(joints >= max(joint_count, 1), 0, joints)  # unweighted slots
        return self.influence_stats.reduce(joints, weights)

    # -- animations ---------------------------------------------------------------

    def _clips(self) -> list[Clip]:
        animations = self.g.animations or []
        names = unique_names(anim.name or f"animation{ai}" for ai, anim in enumerate(animations))
        clips = []
        for ai, anim in enumerate(animations):
            name = names[ai]
            channels, morph = [], []
            samplers = anim.samplers or []
            for ci, ch in enumerate(anim.channels or []):
                what = f"animation {ai} channel {ci}"
                target = ch.target
                if target is None or target.node is None:
                    continue  # allowed by the spec (an extension may define the target)
                if not isinstance(target.node, int) or not 0 <= target.node < len(self.nodes):
                    self.fail(f"{what} targets node {target.node!r}, which does not exist")
                if not isinstance(ch.sampler, int) or not 0 <= ch.sampler < len(samplers):
                    self.fail(f"{what} uses sampler {ch.sampler!r}, which does not exist")
                path = target.path
                if path not in ("translation", "rotation", "scale", "weights"):
                    self.warnings.append(f"{what} animates unknown path {path!r}; ignored")
                    continue
                sampler = samplers[ch.sampler]
                interp = sampler.interpolation or "LINEAR"
                if interp not in INTERPOLATIONS:
                    self.fail(f"{what}: unknown interpolation {interp!r}")
                times, values = self._sampler_data(sampler, f"{what} sampler {ch.sampler}", interp,
                                                   path)
                joint = int(self.joint_of[target.node])
                if path == "weights":
                    morph.append(MorphChannel(joint, interp, times, values))
                else:
                    channels.append(Channel(joint, path, interp, times, values))
            clips.append(build_clip(name, channels, morph))
        return clips

    def _sampler_data(self, sampler, what: str, interp: str, path: str):
        times = self.acc.read(sampler.input, what=f"{what} input")
        if times.shape[1:] != (1,) or times.dtype.kind != "f":
            self.fail(f"{what}: input must be SCALAR floats")
        times = times[:, 0].astype(np.float64)
        if len(times) > 1 and np.any(np.diff(times) <= 0):
            k = int(np.argmax(np.diff(times) <= 0)) + 1
            self.fail(f"{what}: input times are not strictly increasing (key {k})")
        out = self.acc.read(sampler.output, as_float=True, what=f"{what} output")
        out = out.reshape(len(out), -1).astype(np.float64)
        k = len(times)
        per_key = 3 if interp == "CUBICSPLINE" else 1
        if path == "weights":
            if out.size % (k * per_key):
                self.fail(f"{what}: {out.size} weight outputs for {k} keys")
            values = out.reshape(k, per_key, -1) if per_key == 3 else out.reshape(k, -1)
            return times, values
        width = {"translation": 3, "rotation": 4, "scale": 3}[path]
        if out.shape[1] != width:
            self.fail(f"{what}: {path} output has {out.shape[1]} components, expected {width}")
        if len(out) != k * per_key:
            self.fail(f"{what}: {len(out)} outputs for {k} keys of {interp} (expected {k * per_key})")
        if per_key == 3:
            values = out.reshape(k, 3, width)
        else:
            values = out
            if path == "rotation":
                norms = np.linalg.norm(values, axis=1)
                if np.any(norms < 1e-8):
                    self.fail(f"{what}: rotation key {int(np.argmax(norms < 1e-8))} is a zero quaternion")
        return times, values
