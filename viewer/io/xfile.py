"""DirectX .x (text, binary, MSZIP-compressed) into the runtime model.

Coordinates: .x is left-handed with row vectors (p' = p M). The viewer is
right-handed with column vectors, Y up. The conversion is a mirror of Z,
S = diag(1, 1, -1), done here and nowhere else:
  matrices   M' = S M^T S     (transpose: row -> column vectors; S: handedness)
  points     (x, y, z) -> (x, y, -z); normals likewise
  triangles  winding reversed (a mirror turns front faces into back faces)
  rotation keys (w, x, y, z) -> (x, y, -z, w): .x stores the conjugate of the
             frame's rotation (D3DX convention); conjugating and mirroring Z
             leave only z negated
  position keys z negated; scale keys unchanged.
Key times are ticks: AnimTicksPerSecond, or 4800 when absent as D3DX assumes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..anim import quat
from ..anim.clip import Channel, build_clip
from ..anim.mesh import Primitive, Skin, SkinnedMesh
from ..anim.skeleton import Skeleton
from ..anim.transform import compose, decompose
from ..errors import ModelError
from ..model import Material, Model
from . import geometry
from .budget import Budget
from .files import find_case_insensitive, read_file, resolve_inside
from .model_checks import invertible
from .reader_common import InfluenceStats, f32, read_only, unique_names
from .xfile_objects import XObject, XRef, parse_objects
from .xfile_tokens import tokenize

DEFAULT_TICKS = 4800.0
MIRROR = np.diag([1.0, 1.0, -1.0, 1.0])
KNOWN_MESH_CHILDREN = {"MeshNormals", "MeshTextureCoords", "MeshVertexColors", "MeshMaterialList",
                       "XSkinMeshHeader", "SkinWeights", "VertexDuplicationIndices", "FVFData", "DeclData"}


def load_xfile(path: str | Path) -> Model:
    path = Path(path)
    data = read_file(path, path)
    budget = Budget(path)
    budget.add_input(len(data))
    items, info = tokenize(path, data)
    roots = parse_objects(path, items)
    return _Builder(path, roots, info, budget).build()


def to_viewer_matrix(rows: np.ndarray) -> np.ndarray:
    """A .x matrix (16 numbers, row-major, row vectors, left-handed) in the viewer's convention."""
    m = np.asarray(rows, np.float64).reshape(-1, 4, 4)
    return MIRROR @ np.swapaxes(m, -1, -2) @ MIRROR


class _Builder:
    def __init__(self, path: Path, roots: list, info: dict, budget: Budget):
        self.path, self.info, self.budget = path, info, budget
        self._textures: dict[Path, np.ndarray | None] = {}
        self.roots = [r for r in roots if r.type != "template"]
        self.warnings: list[str] = []
        self._warned: set[str] = set()

    def fail(self, problem: str):
        raise ModelError(self.path, problem)

    def warn_once(self, key: str, text: str):
        if key not in self._warned:
            self._warned.add(key)
            self.warnings.append(text)

    def indices(self, values: np.ndarray, upper: int, what: str) -> np.ndarray:
        """Numbers used as indices: whole and in [0, upper), checked before the cast to integers."""
        values = np.asarray(values)
        bad = (values < 0) | (values >= upper) | (values != np.floor(values))
        if bad.any():
            self.fail(f"{what} {values[bad][0]:g} is out of range (0 to {upper - 1})")
        return values.astype(np.int64)

    def count(self, value, what: str, limit: int) -> int:
        if not np.isfinite(value) or value != int(value) or value < 0:
            self.fail(f"{what} is {value!r}, not a count")
        if value > limit:
            self.fail(f"{what} is {int(value)}, but the object holds only {limit} more numbers")
        return int(value)

    # -- the whole file ------------------------------------------------------------

    def build(self) -> Model:
        self.named = {r.name: r for r in self.roots if r.name}
        ticks = DEFAULT_TICKS
        for r in self.roots:
            if r.type == "AnimTicksPerSecond":
                if len(r.nums) < 1 or r.nums[0] <= 0:
                    self.fail("AnimTicksPerSecond must be a positive number")
                ticks = float(r.nums[0])
        self.ticks = ticks
        self._frames()
        skeleton = self._skeleton()
        self.materials: list[Material] = []
        self._material_index: dict[int, int] = {}
        meshes, skins = [], []
        for node, mesh in self.mesh_objects:
            m = self._mesh(node, mesh, skins)
            if m is not None:
                meshes.append(m)
        clips = [self._clip(k, s) for k, s in enumerate(r for r in self.roots if r.type == "AnimationSet")]
        for r in self.roots:
            if r.type not in ("Frame", "Mesh", "Material", "AnimTicksPerSecond", "AnimationSet", "Header"):
                self.warn_once(f"top:{r.type}", f"skipped unknown data object {r.type!r}")
        source = {"x_version": self.info["version"], "x_encoding": self.info["format"],
                  "float_bits": self.info["float_bits"], "ticks_per_second": ticks,
                  "node_count": skeleton.joint_count, "scenes": [], "default_scene": None, **self.stats.as_dict()}
        self.warnings.extend(self.stats.warnings())
        return Model(path=self.path, format="x", skeleton=skeleton, skins=skins, meshes=meshes,
                     materials=self.materials, clips=[c for c in clips if c is not None], warnings=self.warnings,
                     source=source)

    # -- frames -----------------------------------------------------------------------

    def _frames(self):
        self.names, self.parents, self.locals, self.mesh_objects = [], [], [], []
        self.stats = InfluenceStats(unweighted_binding="their mesh's frame")

        def add(name: str, parent: int, matrix: np.ndarray) -> int:
            self.names.append(name)
            self.parents.append(parent)
            self.locals.append(matrix)
            return len(self.names) - 1

        stack = [(r, -1) for r in reversed(self.roots) if r.type in ("Frame", "Mesh")]
        while stack:  # depth first: parents before children
            obj, parent = stack.pop()
            if obj.type == "Mesh":  # a mesh outside any frame gets a node of its own
                node = add(obj.name or f"mesh{len(self.mesh_objects)}", parent, np.eye(4))
                self.mesh_objects.append((node, obj))
                continue
            matrix = np.eye(4)
            for ftm in obj.objects("FrameTransformMatrix"):
                if len(ftm.nums) < 16:
                    self.fail(f"FrameTransformMatrix of frame {obj.name!r} has {len(ftm.nums)} numbers, not 16")
                matrix = to_viewer_matrix(ftm.nums[:16])[0]
            node = add(obj.name or f"frame{len(self.names)}", parent, matrix)
            kids = []
            for child in obj.children:
                if isinstance(child, XObject) and child.type in ("Frame", "Mesh"):
                    if child.type == "Mesh":
                        self.mesh_objects.append((node, child))
                    else:
                        kids.append((child, node))
                elif isinstance(child, XRef):
                    ref = self.named.get(child.name)
                    if ref is not None and ref.type == "Mesh":
                        self.mesh_objects.append((node, ref))
                elif isinstance(child, XObject) and child.type != "FrameTransformMatrix":
                    self.warn_once(f"frame:{child.type}", f"skipped unknown data object {child.type!r} in a frame")
            stack.extend(reversed(kids))
        self.names = unique_names(self.names)  # duplicate frame names: keep both, the later renamed

    def _skeleton(self) -> Skeleton:
        mats = np.array(self.locals).reshape(-1, 4, 4)
        if not len(mats):
            self.fail("no frames and no meshes in the file")
        t, r, s = decompose(mats)
        exact = np.abs(compose(t, r, s) - mats).max(axis=(1, 2)) <= 1e-6 * np.maximum(1, np.abs(mats).max(axis=(1, 2)))
        fixed = np.flatnonzero(~exact)
        return Skeleton(names=tuple(self.names), parents=np.array(self.parents, np.int32), rest_translation=t,
                        rest_rotation=r, rest_scale=s, fixed_local_index=fixed.astype(np.int32),
                        fixed_local_matrix=mats[fixed])

    # -- meshes -----------------------------------------------------------------------

    def _faces(self, nums: np.ndarray, start: int, count: int, what: str):
        """Face lists (k; i0, ..., ik-1) from ``start``: (counts (F,), flat indices, end position)."""
        if count == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64), start
        if start + 4 * count <= len(nums) and np.all(nums[start:start + 4 * count:4] == 3):
            block = nums[start:start + 4 * count].reshape(count, 4)  # all triangles: no scan needed
            return np.full(count, 3, np.int64), block[:, 1:].reshape(-1), start + 4 * count
        counts, flat, pos = np.empty(count, np.int64), [], start
        for f in range(count):  # mixed polygons: one step per face, not per number
            if pos >= len(nums):
                self.fail(f"{what}: face {f} of {count} is missing")
            k = nums[pos]
            if k < 3 or k != int(k) or pos + 1 + k > len(nums):
                self.fail(f"{what}: face {f} has {k:g} indices")
            k = int(k)
            counts[f] = k
            flat.append(nums[pos + 1:pos + 1 + k])
            pos += 1 + k
        return counts, np.concatenate(flat), pos

    def _mesh(self, node: int, mesh: XObject, skins: list) -> SkinnedMesh | None:
        nums = mesh.nums
        what = f"Mesh {mesh.name!r}" if mesh.name else f"the mesh on frame {self.names[node]!r}"
        if len(nums) < 2:
            self.fail(f"{what} has no vertex data")
        nv = self.count(nums[0], f"{what} vertex count", (len(nums) - 1) // 3)
        positions = nums[1:1 + 3 * nv].reshape(nv, 3)
        nf = self.count(nums[1 + 3 * nv], f"{what} face count", len(nums))
        self.budget.charge(nv * 200 + nf * 64, what)  # its share of the decoded arrays
        counts, flat, _ = self._faces(nums, 2 + 3 * nv, nf, what)
        flat = self.indices(flat, nv, f"{what}: face vertex")
        # triangulate (fans) and remember each corner's position within its face
        face_start = np.concatenate([[0], np.cumsum(counts)[:-1]])
        tri_face = np.repeat(np.arange(nf), counts - 2)
        within = np.arange(len(tri_face)) - np.repeat(np.concatenate([[0], np.cumsum(counts - 2)[:-1]]), counts - 2)
        corners = np.stack([face_start[tri_face], face_start[tri_face] + within + 1,
                            face_start[tri_face] + within + 2], axis=1)  # indices into `flat`
        corner_pos = flat[corners]
        normal_idx = None
        normals_src = None
        for child in mesh.children:
            if isinstance(child, XObject) and child.type not in KNOWN_MESH_CHILDREN:
                self.warn_once(f"mesh:{child.type}", f"skipped unknown data object {child.type!r} in a mesh")
        for mn in mesh.objects("MeshNormals")[:1]:
            n = mn.nums
            nn = self.count(n[0], f"{what} normal count", (len(n) - 1) // 3)
            normals_src = n[1:1 + 3 * nn].reshape(nn, 3)
            nfn = self.count(n[1 + 3 * nn], f"{what} normal face count", len(n))
            ncounts, nflat, _ = self._faces(n, 2 + 3 * nn, nfn, f"{what} MeshNormals")
            if nfn != nf or not np.array_equal(ncounts, counts):
                self.warn_once("normals:faces", f"{what}: MeshNormals faces do not match the mesh; normals recomputed")
                normals_src = None
            else:
                normal_idx = self.indices(nflat, nn, f"{what}: MeshNormals normal")[corners]
        uv_src = None
        for tc in mesh.objects("MeshTextureCoords")[:1]:
            n = self.count(tc.nums[0], f"{what} texture coordinate count", (len(tc.nums) - 1) // 2)
            if n != nv:
                self.warn_once("uv", f"{what}: {n} texture coordinates for {nv} vertices; ignored")
            else:
                uv_src = tc.nums[1:1 + 2 * n].reshape(n, 2)
        color_src = None
        for vc in mesh.objects("MeshVertexColors")[:1]:
            n = self.count(vc.nums[0], f"{what} vertex colour count", (len(vc.nums) - 1) // 5)
            rows = vc.nums[1:1 + 5 * n].reshape(n, 5)
            color_src = np.ones((nv, 4))
            idx = self.indices(rows[:, 0], nv, f"{what}: MeshVertexColors vertex")
            color_src[idx] = rows[:, 1:]
        face_material, materials = self._material_list(mesh, nf, what)
        # one vertex per distinct (position, normal) pair: split where normals differ per face
        key = corner_pos.reshape(-1) if normal_idx is None else \
            corner_pos.reshape(-1).astype(np.int64) * (len(normals_src) + 1) + normal_idx.reshape(-1)
        uniq, inverse = np.unique(key, return_inverse=True)
        tri = inverse.reshape(-1, 3)
        first = np.zeros(len(uniq), np.int64)
        first[inverse] = np.arange(len(key))
        vpos = corner_pos.reshape(-1)[first]
        mirror = np.array([1.0, 1.0, -1.0])
        out_pos = positions[vpos] * mirror
        tri = tri[:, [0, 2, 1]]  # the mirror reverses the winding
        if normal_idx is not None:
            out_nrm = geometry.unit(normals_src[normal_idx.reshape(-1)[first]] * mirror)
        else:
            out_nrm = geometry.smooth_normals(out_pos, tri.reshape(-1))
        out_uv = None if uv_src is None else uv_src[vpos]
        out_col = None if color_src is None else color_src[vpos]
        skin_index, joints, weights = self._skin(mesh, node, nv, vpos, what, skins)
        prims = []
        for slot, mat in enumerate(materials):
            tris = tri[face_material[tri_face] == slot]
            if not len(tris):
                continue
            used, local = np.unique(tris.reshape(-1), return_inverse=True)
            prims.append(Primitive(
                positions=f32(out_pos[used]), normals=f32(out_nrm[used]),
                indices=read_only(local.astype(np.uint32)),
                texcoords=None if out_uv is None else f32(out_uv[used]),
                colors=None if out_col is None else f32(out_col[used]),
                joints=None if joints is None else read_only(joints[used].astype(np.uint16)),
                weights=None if weights is None else f32(weights[used]), material=mat))
        if not prims:
            return None
        return SkinnedMesh(name=mesh.name or self.names[node], node=node, primitives=tuple(prims), skin=skin_index,
                           source_node=node)

    def _material_list(self, mesh: XObject, nf: int, what: str):
        """Per-face material slots (F,) and the model material index of each slot."""
        lists = mesh.objects("MeshMaterialList")
        if not lists:
            return np.zeros(nf, np.int64), [self._default_material()]
        ml = lists[0]
        n = ml.nums
        nmat = self.count(n[0], f"{what} material count", 1 << 16)
        nidx = self.count(n[1], f"{what} material face count", len(n) - 2)
        slots = n[2:2 + nidx]
        if nidx == 1 or nidx < nf:  # one index for every face, or too few: repeat the last
            slots = np.concatenate([slots, np.full(nf - nidx, slots[-1] if nidx else 0)])[:nf]
        slots = slots[:nf]
        mats = []
        for child in ml.children:
            if isinstance(child, XObject) and child.type == "Material":
                mats.append(self._material(child))
            elif isinstance(child, XRef):
                ref = self.named.get(child.name)
                if ref is None or ref.type != "Material":
                    self.warn_once(f"mat:{child.name}", f"material {child.name!r} is not defined; drawn grey")
                    mats.append(self._default_material())
                else:
                    mats.append(self._material(ref))
        while len(mats) < max(nmat, 1):
            mats.append(self._default_material())
        return self.indices(slots, len(mats), f"{what}: face material"), mats

    def _default_material(self) -> int:
        key = -1
        if key not in self._material_index:
            self.materials.append(Material(name="default", base_color_factor=(0.8, 0.8, 0.8, 1.0)))
            self._material_index[key] = len(self.materials) - 1
        return self._material_index[key]

    def _material(self, obj: XObject) -> int:
        key = id(obj)
        if key in self._material_index:
            return self._material_index[key]
        n = obj.nums
        color = tuple(float(v) for v in n[:4]) if len(n) >= 4 else (0.8, 0.8, 0.8, 1.0)
        texture = None
        for tf in obj.objects("TextureFilename")[:1]:
            if tf.strings:
                texture = self._texture(tf.strings[0])
        self.materials.append(Material(name=obj.name or f"material{len(self.materials)}",
                                       base_color_factor=color, base_color_texture=texture))
        self._material_index[key] = len(self.materials) - 1
        return self._material_index[key]

    def _texture(self, name: str):
        """The image a TextureFilename names, decoded once however many materials share it.

        Found as DirectX tools find it: the path as written (any case, per folder), else the bare
        file name next to the model (``tiny\\Tiny_skin.dds`` beside tiny_4anim.x). Not found or not
        decodable: a warning, and the material is drawn untextured.
        """
        from .images import decode_image

        try:
            written = resolve_inside(self.path, name, "texture")
            folder = Path(self.path).resolve().parent
            rel = written.relative_to(folder).as_posix()
            target = find_case_insensitive(folder, rel) or find_case_insensitive(folder, written.name)
            if target is None or not target.is_file():
                self.warn_once(f"tex:{name}", f"texture {name!r} not found next to the model or where it says; "
                                              "drawn untextured")
                return None
            if target not in self._textures:
                self._textures[target] = None
                data = read_file(target, self.path)
                self.budget.add_input(len(data))
                self._textures[target] = decode_image(data, self.budget, f"texture {name!r}")
            return self._textures[target]
        except ModelError as e:
            self.warn_once(f"tex:{name}", f"texture {name!r} not loaded: {e.problem}; drawn untextured")
        except ValueError as e:
            self.warn_once(f"tex:{name}", f"texture {name!r} could not be decoded ({e}); drawn untextured")
        return None

    # -- skins ------------------------------------------------------------------------

    def _skin(self, mesh: XObject, node: int, nv: int, vpos: np.ndarray, what: str, skins: list):
        weights_objs = mesh.objects("SkinWeights")
        if not weights_objs:
            return None, None, None
        index = {n: i for i, n in enumerate(self.names)}
        bones, ibms, rows = [], [], []
        for sw in weights_objs:
            name = sw.strings[0] if sw.strings else None
            n = sw.nums
            label = f"SkinWeights {name!r}"
            if not len(n):
                self.fail(f"{label} has no data")
            count = self.count(n[0], f"{label} weight count", (len(n) - 17) // 2)
            idx = self.indices(n[1:1 + count], nv, f"{label}: vertex index ({what} has {nv} vertices)")
            w = n[1 + count:1 + 2 * count]
            if np.any(w < 0):
                self.fail(f"{label} has negative weights")
            if name not in index:
                self.warn_once(f"bone:{name}", f"{label} names frame {name!r}, which does not exist; ignored")
                continue
            slot = len(bones)
            bones.append(index[name])
            ibms.append(to_viewer_matrix(n[1 + 2 * count:17 + 2 * count])[0])
            rows.append(np.stack([idx, np.full(count, slot), w], axis=1))
        if not bones:
            return None, None, None
        trip = np.concatenate(rows) if rows else np.zeros((0, 3))
        trip = trip[trip[:, 2] > 0]
        # dense per original vertex: rank each (vertex, bone) pair within its vertex
        order = np.lexsort((-trip[:, 2], trip[:, 0]))
        trip = trip[order]
        v = trip[:, 0].astype(np.int64)
        starts = np.searchsorted(v, np.arange(nv))
        rank = np.arange(len(v)) - starts[v]
        width = max(int(rank.max()) + 1 if len(rank) else 1, 1)
        dense_j = np.zeros((nv, width), np.int64)
        dense_w = np.zeros((nv, width))
        dense_j[v, rank] = trip[:, 1].astype(np.int64)
        dense_w[v, rank] = trip[:, 2]
        nonzero = (dense_w > 0).sum(1)
        empty = nonzero == 0
        if np.any(empty[vpos]):
            # Vertices no bone weights follow the mesh's own frame rigidly instead of collapsing.
            slot = len(bones)
            bones.append(node)
            ibms.append(None)
            dense_j[empty, 0] = slot
            dense_w[empty, 0] = 1.0
        joints, weights = self.stats.reduce(dense_j[vpos], dense_w[vpos])
        self.stats.unweighted_vertices += int(empty[vpos].sum())
        ibm = np.stack([m if m is not None else self._inverse_rest_world(node) for m in ibms])
        skins.append(Skin(name=mesh.name or self.names[node], joints=np.array(bones, np.int32), inverse_bind=ibm))
        return len(skins) - 1, joints, weights

    def _inverse_rest_world(self, node: int) -> np.ndarray:
        m = np.eye(4)
        j = node
        while j >= 0:
            m = self.locals[j] @ m
            j = self.parents[j]
        return np.linalg.inv(m) if invertible(m[None])[0] else np.eye(4)

    # -- animation sets ---------------------------------------------------------------

    def _clip(self, k: int, aset: XObject):
        index = {n: i for i, n in enumerate(self.names)}
        name = aset.name or f"set{k}"
        channels = []
        for anim in aset.objects("Animation"):
            refs = [c.name for c in anim.children if isinstance(c, XRef)] + \
                   [c.name for c in anim.children if isinstance(c, XObject) and c.type == "Frame" and c.name]
            if not refs:
                self.warn_once(f"anim:noref:{name}", f"an Animation in {name!r} names no frame; ignored")
                continue
            target = refs[0]
            if target not in index:
                self.warn_once(f"anim:{target}", f"animation of {target!r}: no such frame; ignored")
                continue
            joint = index[target]
            for key in anim.objects("AnimationKey"):
                channels += self._keys(key, joint, f"AnimationKey of {target!r} in {name!r}")
            for child in anim.children:
                if isinstance(child, XObject) and child.type not in ("AnimationKey", "AnimationOptions", "Frame"):
                    self.warn_once(f"anim:{child.type}", f"skipped unknown data object {child.type!r} in an animation")
        return build_clip(name, channels)

    def _keys(self, key: XObject, joint: int, what: str) -> list[Channel]:
        n = key.nums
        if len(n) < 2:
            self.fail(f"{what} has no keys")
        ktype = n[0]
        width = {0: 4, 1: 3, 2: 3, 3: 16, 4: 16}.get(ktype)
        if width is None:
            self.fail(f"{what}: unknown key type {ktype:g}")
        count = self.count(n[1], f"{what} key count", (len(n) - 2) // (2 + width))
        block = n[2:2 + count * (2 + width)].reshape(count, 2 + width)
        if not np.all(block[:, 1] == width):
            self.fail(f"{what}: keys of type {ktype} must have {width} values")
        times = block[:, 0] / self.ticks
        values = block[:, 2:]
        keep = np.concatenate([[True], np.diff(times) > 0]) if count else np.zeros(0, bool)
        if count and not np.all(np.diff(times) >= 0):
            self.fail(f"{what}: key times go backwards")
        times, values = times[keep], values[keep]
        if not len(times):
            return []
        if ktype == 0:
            if np.any(np.linalg.norm(values, axis=1) < 1e-8):
                self.fail(f"{what}: a zero quaternion")
            q = np.stack([values[:, 1], values[:, 2], -values[:, 3], values[:, 0]], axis=1)  # see module doc
            return [Channel(joint, "rotation", "LINEAR", times, quat.normalize(q))]
        if ktype == 1:
            return [Channel(joint, "scale", "LINEAR", times, values)]
        if ktype == 2:
            return [Channel(joint, "translation", "LINEAR", times, values * np.array([1.0, 1.0, -1.0]))]
        mats = to_viewer_matrix(values)
        t, r, s = decompose(mats)
        err = np.abs(compose(t, r, s) - mats).max()
        if err > 1e-4 * max(1.0, float(np.abs(mats).max())):
            self.warn_once(f"shear:{joint}", f"{what}: matrix keys carry shear; decomposed with error {err:.2g}")
        r = _continuous(r)
        return [Channel(joint, "translation", "LINEAR", times, t), Channel(joint, "rotation", "LINEAR", times, r),
                Channel(joint, "scale", "LINEAR", times, s)]


def _continuous(q: np.ndarray) -> np.ndarray:
    """Decomposed quaternions kept in one hemisphere key to key (slerp then takes the short way)."""
    if len(q) < 2:
        return q
    flips = np.sum(q[1:] * q[:-1], axis=1) < 0
    sign = np.concatenate([[1.0], np.cumprod(np.where(flips, -1.0, 1.0))])
    return q * sign[:, None]
