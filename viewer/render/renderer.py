"""Drawing a posed model: palettes to the GPU, the skinning shader blends the vertices.

Per frame the CPU work is one palette upload per skin (a single buffer write
of the whole (K, rows, 4) array) plus a few uniforms per primitive; nothing
runs per joint in Python.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from ..anim.mesh import SkinnedMesh
from ..anim.morph import morph_primitive
from ..anim.pose import Pose
from ..anim.skinning import cpu_skin, cpu_skin_dqs, dual_quaternions, limit_influences
from .bone_figure import bone_figure
from .camera import OrbitCamera
from .gpu_mesh import GpuPrimitive, interleave, row_texture, upload_primitive, upload_texture
from .overlays import LineBatch, bone_lines, bone_pairs, grid_lines
from .palette import PaletteStore, choose_storage, lbs_rows, ubo_capacity
from .programs import Programs

SKY = (0.30, 0.32, 0.38)
GROUND = (0.11, 0.10, 0.09)


@dataclass
class RenderOptions:
    skinning: str = "lbs"  # "lbs" | "dqs"
    max_influences: int = 8  # 1..8: keep the k largest per vertex (files have at most 8 after reading)
    cpu_skinning: bool = False
    # "prepass": skin each vertex once into a GPU buffer (transform feedback), then draw it;
    # "direct": skin inside the draw's vertex shader (re-run for every index on llvmpipe).
    skin_pass: str = "prepass"
    wireframe: bool = False
    heat_joint: int | None = None  # skeleton joint whose skin weights colour the mesh
    skeleton: bool = False
    grid: bool = True
    background: tuple[float, float, float] = (0.15, 0.16, 0.19)


def _set(prog: moderngl.Program, name: str, value):
    if name in prog:
        prog[name].value = value


def _set_matrix(prog: moderngl.Program, name: str, m: np.ndarray):
    if name in prog:
        prog[name].write(np.ascontiguousarray(np.asarray(m).T, np.float32))


class ModelRenderer:
    def __init__(self, ctx: moderngl.Context, model, palette: str = "auto",
                 programs: Programs | None = None, max_texture_size: int | None = None):
        self.ctx, self.model = ctx, model
        self.programs = programs or Programs(ctx)
        self.meshes: list[tuple[object, list[GpuPrimitive]]] = [
            (m, [upload_primitive(ctx, p, dynamic=True) for p in m.primitives])
            for m in model.meshes if m.in_scene
        ]
        skins = list(model.skins)
        self.figure_skin = None
        if not self.meshes:  # a bare skeleton (BVH): draw it as solid bones, skinned like any mesh
            prim, self.figure_skin = bone_figure(model.skeleton)
            figure = SkinnedMesh(name="bone figure", node=0, primitives=(prim,), skin=len(skins))
            self.meshes.append((figure, [upload_primitive(ctx, prim, dynamic=True)]))
            skins.append(self.figure_skin)
        max_joints = max((len(s.joints) for s in skins), default=1)
        self.storage = choose_storage(ctx, max_joints, palette)
        capacity = ubo_capacity(max_joints)
        self.palettes = [PaletteStore(ctx, len(s.joints), self.storage, capacity) for s in skins]
        # one weights texture per morphed mesh, rewritten each frame (its deltas live per primitive)
        self.morph_weights = {i: row_texture(ctx, np.zeros((m.target_count, 2), np.float32), 2)
                              for i, (m, _) in enumerate(self.meshes) if m.target_count}
        self.morph_active = {i: 0 for i in self.morph_weights}  # non-zero weights per morphed mesh
        self.textures = [None if m.base_color_texture is None
                         else upload_texture(ctx, m.base_color_texture, max_texture_size) for m in model.materials]
        lines = self.programs.lines()
        self.grid = LineBatch(ctx, lines, 512)
        self.bones = LineBatch(ctx, lines, 256)
        skel = model.skeleton
        joints = np.unique(np.concatenate([s.joints for s in model.skins])) if model.skins \
            else np.arange(skel.joint_count)
        self.bone_pairs = bone_pairs(skel.parents, joints)
        # skeleton joint -> its index in each skin (-1 where the skin does not use it)
        self.skin_slot = []
        for s in skins:  # the bone figure's too
            slot = np.full(skel.joint_count, -1, np.int32)
            slot[s.joints] = np.arange(len(s.joints), dtype=np.int32)
            self.skin_slot.append(slot)
        self._grid_key = None
        self._cpu_dirty = False

    # -- per frame ------------------------------------------------------------------

    def palette_defines(self, skinning: str) -> dict:
        if not self.palettes:
            return {"PALETTE_UBO": 4}  # no skin: only the static path is drawn
        return self.palettes[0].defines(skinning)

    def program(self, skinning: str, skinned: bool = True, capture: bool = False,
                extra: dict | None = None) -> moderngl.Program:
        return self.programs.mesh(self.palette_defines(skinning), skinning, skinned, capture, extra)

    def upload_morph_weights(self, pose: Pose, index: int = 0):
        """Each morphed mesh's non-zero weights at batch entry ``index``, as (target, weight) pairs:
        the shader loops over the active targets only (a face rig has dozens, a few at a time)."""
        layout = self.model.skeleton.morph
        flat = layout.rest if pose.morph_weights is None else pose.morph_weights[index]
        for i, tex in self.morph_weights.items():
            w = flat[layout.slots(self.meshes[i][0].node)]
            active = np.flatnonzero(w)
            pairs = np.zeros((tex.width * tex.height, 2), np.float32)
            pairs[:len(active), 0] = active
            pairs[:len(active), 1] = w[active]
            tex.write(pairs.tobytes())
            self.morph_active[i] = len(active)

    def _bind_morph(self, prog: moderngl.Program, mesh_index: int, gp: GpuPrimitive):
        if gp.morph_deltas is None or "morph_deltas" not in prog:
            return
        gp.morph_deltas.use(2)
        self.morph_weights[mesh_index].use(3)
        prog["morph_deltas"].value = 2
        prog["morph_weights"].value = 3
        _set(prog, "u_morph_count", self.morph_active[mesh_index])
        _set(prog, "u_vertex_count", gp.vertex_count)

    def skin_palettes(self, pose: Pose, index: int = 0) -> list[np.ndarray]:
        """(K, 4, 4) float32 palettes of entry ``index``: the model's skins, then the bone figure's."""
        pals = [p[index] for p in pose.palettes]
        if self.figure_skin is not None:
            pals.append((pose.world[index] @ self.figure_skin.inverse_bind).astype(np.float32))
        return pals

    def upload_palettes(self, pose: Pose, skinning: str, index: int = 0):
        for store, pal in zip(self.palettes, self.skin_palettes(pose, index), strict=True):
            store.upload(dual_quaternions(pal) if skinning == "dqs" else lbs_rows(pal))

    def draw(self, pose: Pose, camera: OrbitCamera, aspect: float, options: RenderOptions,
             ground: tuple[np.ndarray, np.ndarray] | None = None, index: int = 0):
        """Draw batch entry ``index`` of ``pose`` into the bound framebuffer."""
        ctx = self.ctx
        ctx.clear(*options.background, 1.0)
        ctx.enable(moderngl.DEPTH_TEST)
        view_proj = camera.view_projection(aspect)
        if options.grid and ground is not None:
            self._draw_grid(view_proj, *ground)
        skinning = options.skinning
        if options.cpu_skinning:
            self._cpu_skin_into_buffers(pose, options, index)
        else:
            self.upload_palettes(pose, skinning, index)
            self.upload_morph_weights(pose, index)
            if self._cpu_dirty:  # restore the bind-pose vertices after a CPU-skinned frame
                for _, prims in self.meshes:
                    for gp in prims:
                        gp.vbo.write(interleave(gp.source).tobytes())
                self._cpu_dirty = False
        prepass = options.skin_pass == "prepass" and not options.cpu_skinning
        if prepass:
            self._skinning_pass(options, pose, index)
        ctx.wireframe = options.wireframe
        self._draw_meshes(pose, camera, view_proj, options, prepass, index)
        ctx.wireframe = False
        ctx.disable(moderngl.CULL_FACE)
        if options.skeleton and len(self.bone_pairs):
            ctx.disable(moderngl.DEPTH_TEST)
            self.bones.set(bone_lines(pose.world[index], self.bone_pairs))
            self.bones.draw(view_proj)
            ctx.enable(moderngl.DEPTH_TEST)

    def _draw_meshes(self, pose: Pose, camera: OrbitCamera, view_proj, options: RenderOptions, prepass: bool,
                     index: int):
        prepared: set = set()
        for mi, (mesh, prims) in enumerate(self.meshes):
            skinned = mesh.skin is not None and not options.cpu_skinning
            passed = prepass and self._in_pass(mesh)  # already in world space: the passthrough draws it
            heat = -1
            if options.heat_joint is not None and mesh.skin is not None:
                heat = int(self.skin_slot[mesh.skin][options.heat_joint])
            for gp in prims:
                if passed:
                    prog = self.programs.passthrough()
                else:  # (the CPU path wrote morphed, skinned vertices: no switches)
                    prog = self.program(options.skinning, skinned,
                                        extra=None if options.cpu_skinning else gp.defines)
                if prog.glo not in prepared:
                    prepared.add(prog.glo)
                    _set_matrix(prog, "u_view_proj", view_proj)
                    _set(prog, "u_max_influences", int(options.max_influences))
                    _set(prog, "u_eye", tuple(camera.eye()))
                    self._set_lights(prog, camera)
                _set(prog, "u_heat_joint", heat if mesh.skin is not None else -1)
                _set(prog, "u_heat_map", options.heat_joint is not None)
                if skinned and not passed:
                    self.palettes[mesh.skin].bind(prog, 0)
                elif not skinned and not passed:
                    model_matrix = np.eye(4) if (options.cpu_skinning and mesh.skin is not None) \
                        else pose.world[index, mesh.node]
                    _set_matrix(prog, "u_model", model_matrix)
                if not passed and not options.cpu_skinning:
                    self._bind_morph(prog, mi, gp)
                self._set_material(prog, gp.material)
                vao = gp.skinned_draw_vao(self.ctx, prog) if passed else gp.vao(self.ctx, prog)
                vao.render(moderngl.TRIANGLES, vertices=gp.index_count)

    def _cpu_skin_into_buffers(self, pose: Pose, options: RenderOptions, index: int):
        """The CPU reference path: morph and skin on the CPU and draw the result as static geometry."""
        pals = self.skin_palettes(pose, index)  # the model's skins, then the bone figure's
        dq = [dual_quaternions(p) for p in pals] if options.skinning == "dqs" else None
        layout = self.model.skeleton.morph
        flat = layout.rest if pose.morph_weights is None else pose.morph_weights[index]
        for mesh, prims in self.meshes:
            if mesh.skin is None and not mesh.target_count:
                continue
            w = flat[layout.slots(mesh.node)] if mesh.target_count else None
            for gp in prims:
                src = gp.source
                p, n = morph_primitive(src, w)  # morph, then skin (static meshes: morph only)
                if mesh.skin is not None:
                    joints, weights = limit_influences(src.joints, src.weights, options.max_influences)
                    if dq is not None:
                        p, n = cpu_skin_dqs(p, joints, weights, dq[mesh.skin], n)
                    else:
                        p, n = cpu_skin(p, joints, weights, pals[mesh.skin], n)
                gp.vbo.write(interleave(src, positions=p, normals=n).tobytes())
        self._cpu_dirty = True

    def _set_material(self, prog, material: int | None):
        mat = self.model.materials[material] if material is not None else None
        # glTF's single-sided default: cull back faces (half the fragments on closed meshes)
        if mat is not None and mat.double_sided:
            self.ctx.disable(moderngl.CULL_FACE)
        else:
            self.ctx.enable(moderngl.CULL_FACE)
        factor = mat.base_color_factor if mat is not None else (0.8, 0.8, 0.8, 1.0)
        _set(prog, "u_base_color", tuple(map(float, factor)))
        tex = self.textures[material] if material is not None else None
        _set(prog, "u_textured", tex is not None)
        if tex is not None:
            _set(prog, "u_texture", 1)
            tex.use(1)

    def _set_lights(self, prog, camera: OrbitCamera):
        rot = camera.view()[:3, :3].T  # view -> world for directions
        key = rot @ np.array([-0.45, 0.75, 0.55])
        fill = rot @ np.array([0.7, 0.1, 0.45])
        _set(prog, "u_key_dir", tuple(key / np.linalg.norm(key)))
        _set(prog, "u_fill_dir", tuple(fill / np.linalg.norm(fill)))
        _set(prog, "u_sky", SKY)
        _set(prog, "u_ground", GROUND)

    def _draw_grid(self, view_proj, lo, hi):
        key = (tuple(np.round(lo, 6)), tuple(np.round(hi, 6)))
        size = float(max(hi[0] - lo[0], hi[2] - lo[2], hi[1] - lo[1])) * 1.5
        center = (lo + hi) / 2
        if key != self._grid_key:
            self.grid.set(grid_lines(center, size, float(lo[1])))
            self._grid_key = key
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        self.grid.draw(view_proj, fade_center=center, fade_radius=size)
        self.ctx.disable(moderngl.BLEND)

    # -- capture for tests -----------------------------------------------------------

    @staticmethod
    def _in_pass(mesh) -> bool:
        """Skinned or morphed meshes are transformed once per vertex in the pass, not once per index."""
        return mesh.skin is not None or mesh.target_count > 0

    def _skinning_pass(self, options: RenderOptions, pose: Pose, index: int = 0):
        """Morph and skin (rigid morphed meshes: morph and place) every vertex once, into its GPU buffer."""
        draw_prog = self.programs.passthrough()
        for mi, (mesh, prims) in enumerate(self.meshes):
            if not self._in_pass(mesh):
                continue
            skinned = mesh.skin is not None
            for gp in prims:
                prog = self.program(options.skinning, skinned, capture=True, extra=gp.defines)
                if skinned:
                    _set(prog, "u_max_influences", int(options.max_influences))
                    self.palettes[mesh.skin].bind(prog, 0)
                else:
                    _set_matrix(prog, "u_model", pose.world[index, mesh.node])
                self._bind_morph(prog, mi, gp)
                gp.skinned_draw_vao(self.ctx, draw_prog)  # makes the output buffer
                gp.vao(self.ctx, prog, indexed=False).transform(gp.skinned_vbo, moderngl.POINTS,
                                                                 vertices=gp.vertex_count)

    def capture_positions(self, pose: Pose, options: RenderOptions, index: int = 0) -> list[np.ndarray]:
        """World positions the vertex shaders compute, per drawn primitive (transform feedback)."""
        self.upload_palettes(pose, options.skinning, index)
        self.upload_morph_weights(pose, index)
        self._skinning_pass(options, pose, index)
        out = []
        for mi, (mesh, prims) in enumerate(self.meshes):
            if self._in_pass(mesh):
                out += [np.frombuffer(gp.skinned_vbo.read(), np.float32).reshape(-1, 6)[:, :3].copy()
                        for gp in prims]
                continue
            for gp in prims:
                static = self.program(options.skinning, False, capture=True, extra=gp.defines)
                _set_matrix(static, "u_model", pose.world[index, mesh.node])
                self._bind_morph(static, mi, gp)
                buf = self.ctx.buffer(reserve=gp.vertex_count * 24)
                gp.vao(self.ctx, static, indexed=False).transform(buf, moderngl.POINTS,
                                                                  vertices=gp.vertex_count)
                out.append(np.frombuffer(buf.read(), np.float32).reshape(-1, 6)[:, :3].copy())
                buf.release()
        return out

    def release(self):
        for _, prims in self.meshes:
            for gp in prims:
                gp.release()
        for t in self.textures:
            if t is not None:
                t.release()
        for p in self.palettes:
            p.release()
        for t in self.morph_weights.values():
            t.release()
        self.grid.release()
        self.bones.release()
