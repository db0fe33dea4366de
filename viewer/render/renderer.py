"""Drawing a posed model: palettes to the GPU, the skinning shader blends the vertices.

Per frame the CPU work is one palette upload per skin (a single buffer write
of the whole (K, rows, 4) array) plus a few uniforms per primitive; nothing
runs per joint in Python.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from ..anim.deform import Deformer
from ..anim.mesh import SkinnedMesh
from ..anim.pose import Pose
from ..anim.skinning import dual_quaternions
from . import pbr
from .bone_figure import bone_figure
from .camera import OrbitCamera
from .gpu_mesh import GpuPrimitive, interleave, row_texture, upload_primitive
from .overlays import LineBatch, bone_lines, bone_pairs, grid_lines
from .palette import PaletteStore, choose_storage, lbs_rows, ubo_capacity
from .programs import Programs

LOOKS = ("pbr", "fast")
# a primitive with more vertices than this casts its ground shadow as vertex splats: dense enough
# to cover its silhouette in the 64^2 coverage map, and 5x fewer vertices than its triangles
SPLAT_VERTICES = 8192

SKY = (0.30, 0.32, 0.38)
GROUND = (0.11, 0.10, 0.09)

# Texture units: 0 the palette (texture path), 1-5 the material's textures and 6-7 the studio (render.pbr),
# 8-9 the morph targets' deltas and weights (vertex stage).
MORPH_DELTAS_UNIT, MORPH_WEIGHTS_UNIT = 8, 9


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
    # "pbr": glTF's metallic-roughness BRDF under the studio's image-based light, tone mapped,
    # with a ground shadow; "fast": the key + fill + ambient of lit.frag
    look: str = "pbr"
    tone_map: str = "neutral"  # "neutral" (Khronos PBR Neutral) | "aces"
    exposure: float = 0.0  # EV: colours x 2^exposure before the tone map
    shadow: bool = True  # the soft ground shadow (pbr look)


def _set(prog: moderngl.Program, name: str, value):
    if name in prog:
        prog[name].value = value


def _set_matrix(prog: moderngl.Program, name: str, m: np.ndarray):
    if name in prog:
        prog[name].write(np.ascontiguousarray(np.asarray(m).T, np.float32))


class ModelRenderer:
    """One model's GPU side: its buffers, textures, palettes and shader variants, drawn per frame.

    It owns every GL object it makes (its ``Programs`` too, unless handed one): ``release`` frees
    them all, and a constructor that fails half-way frees what it made, so a model closed or
    replaced leaves nothing on the context."""

    def __init__(self, ctx: moderngl.Context, model, palette: str = "auto",
                 programs: Programs | None = None, max_texture_size: int | None = None):
        self.ctx, self.model = ctx, model
        self._own_programs = programs is None
        self.programs = programs or Programs(ctx)
        self.meshes: list[tuple[object, list[GpuPrimitive]]] = []
        self.palettes: list[PaletteStore] = []
        self.morph_weights: dict[int, moderngl.Texture] = {}
        self.textures = self.grid = self.bones = None
        self._studio = self._shadow = None
        try:
            self._upload(model, palette, max_texture_size)
        except BaseException:
            self.release()
            raise
        self._grid_key = None
        self._cpu_dirty = False

    def _upload(self, model, palette: str, max_texture_size: int | None):
        ctx = self.ctx
        for m in model.meshes:
            if m.in_scene:
                prims = []
                self.meshes.append((m, prims))
                prims.extend(upload_primitive(ctx, p, dynamic=True) for p in m.primitives)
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
        for s in skins:
            self.palettes.append(PaletteStore(ctx, len(s.joints), self.storage, capacity))
        # one weights texture per morphed mesh, rewritten each frame (its deltas live per primitive)
        for i, (m, _) in enumerate(self.meshes):
            if m.target_count:
                self.morph_weights[i] = row_texture(ctx, np.zeros((m.target_count, 2), np.float32), 2)
        self.morph_active = {i: 0 for i in self.morph_weights}  # non-zero weights per morphed mesh
        self.textures = pbr.MaterialTextures(ctx, model.materials, max_texture_size)
        self.blend_order = _blend_sort_points(self.meshes, model)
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
        gp.morph_deltas.use(MORPH_DELTAS_UNIT)
        self.morph_weights[mesh_index].use(MORPH_WEIGHTS_UNIT)
        prog["morph_deltas"].value = MORPH_DELTAS_UNIT
        prog["morph_weights"].value = MORPH_WEIGHTS_UNIT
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
        view_proj = camera.view_projection(aspect)
        self._prepare_vertices(pose, options, index)
        look_pbr = options.look == "pbr" and options.heat_joint is None
        if look_pbr and options.shadow and ground is not None:
            self.shadow().render(lambda vp: self._draw_meshes(pose, vp, options, index, "caster"),
                                 self.studio().key_direction, *ground)
        ctx.clear(*options.background, 1.0)
        ctx.enable(moderngl.DEPTH_TEST)
        if options.grid and ground is not None:
            self._draw_grid(view_proj, *ground)
        if look_pbr and options.shadow and ground is not None:
            self._shadow.draw(view_proj)
        ctx.wireframe = options.wireframe
        self._draw_meshes(pose, view_proj, options, index, "pbr" if look_pbr else "fast", camera)
        ctx.wireframe = False
        ctx.disable(moderngl.CULL_FACE)
        if options.skeleton and len(self.bone_pairs):
            ctx.disable(moderngl.DEPTH_TEST)
            self.bones.set(bone_lines(pose.world[index], self.bone_pairs))
            self.bones.draw(view_proj)
            ctx.enable(moderngl.DEPTH_TEST)

    def studio(self) -> pbr.StudioTextures:
        if self._studio is None:
            self._studio = pbr.StudioTextures(self.ctx)
        return self._studio

    def shadow(self):
        if self._shadow is None:
            from .ground_shadow import GroundShadow

            self._shadow = GroundShadow(self.ctx, self.programs)
        return self._shadow

    def _prepare_vertices(self, pose: Pose, options: RenderOptions, index: int):
        """Palettes up and the skinning pass (or the CPU reference skinned into the buffers)."""
        if options.cpu_skinning:
            self._cpu_skin_into_buffers(pose, options, index)
            return
        self.upload_palettes(pose, options.skinning, index)
        self.upload_morph_weights(pose, index)
        self._restore_bind_vertices()
        if options.skin_pass == "prepass":
            self._skinning_pass(options, pose, index)

    def _restore_bind_vertices(self):
        """The bind-pose vertices back in the buffers after a CPU-skinned frame wrote posed ones."""
        if self._cpu_dirty:
            for _, prims in self.meshes:
                for gp in prims:
                    gp.vbo.write(interleave(gp.source).tobytes())
            self._cpu_dirty = False

    def _program_for(self, kind: str, skinned: bool, prepassed: bool, options: RenderOptions,
                     gp: GpuPrimitive) -> moderngl.Program:
        """The program drawing one primitive: the fast look, the PBR variant its material needs,
        or the shadow caster's coverage; the vertex stage as the primitive needs it (eight
        influences, morph targets) unless the pass or the CPU already transformed it."""
        material = gp.material
        if kind == "fast":
            frag, defines = "lit.frag", None
        elif kind == "caster":
            frag, defines = "shadow_mask.frag", None
        else:
            mat = self.model.materials[material] if material is not None else None
            frag = "pbr.frag"
            defines = pbr.material_defines(mat, self._material_textures(material), options.tone_map)
        if prepassed:  # the pass's tangents, and all eight bind-pose influences for the heat map
            keep = {k: True for k in ("INFLUENCES8", "TANGENT") if gp.defines.get(k)}
            return self.programs.passthrough(frag, (defines or {}) | keep)
        extra = gp.defines
        if options.cpu_skinning:  # the CPU path draws posed vertices as they are, tangents included
            extra = {"TANGENT": True} if gp.defines.get("TANGENT") else None
        return self.programs.mesh(self.palette_defines(options.skinning), options.skinning, skinned,
                                  extra=extra, frag=frag, frag_defines=defines)

    def _material_textures(self, material: int | None) -> dict:
        return self.textures.per_material[material] if material is not None else {}

    def _frame_uniforms(self, prog, view_proj, options: RenderOptions, kind: str, camera):
        _set_matrix(prog, "u_view_proj", view_proj)
        _set(prog, "u_max_influences", int(options.max_influences))
        if camera is not None:
            _set(prog, "u_eye", tuple(camera.eye()))
        if kind == "fast":
            self._set_lights(prog, camera)
        elif kind == "pbr":
            self.studio().bind(prog)
            _set(prog, "u_exposure", float(2.0 ** options.exposure))

    def _draw_meshes(self, pose: Pose, view_proj, options: RenderOptions, index: int, kind: str,
                     camera: OrbitCamera | None = None):
        """Every primitive with the ``kind`` of program: opaque first, then blended ones back to front."""
        prepass = options.skin_pass == "prepass" and not options.cpu_skinning
        ready = set()
        items = [(mi, mesh, gp) for mi, (mesh, prims) in enumerate(self.meshes) for gp in prims]
        blended = [] if kind != "pbr" else [it for it in items if self._blended(it[2].material)]
        if blended:
            order = self.blend_order.back_to_front(pose, index, camera.eye(), [id(gp) for _, _, gp in blended])
            blended = [blended[i] for i in order]
            items = [it for it in items if not self._blended(it[2].material)]
        for pass_items, blend in ((items, False), (blended, True)):
            if blend and pass_items:
                self.ctx.enable(moderngl.BLEND)
                self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
                self.ctx.fbo.depth_mask = False
            for mi, mesh, gp in pass_items:
                # glTF: a node whose world matrix mirrors turns its triangles' winding round
                mirrored = mesh.skin is None and np.linalg.det(pose.world[index, mesh.node, :3, :3]) < 0
                self.ctx.front_face = "cw" if mirrored else "ccw"
                skinned = mesh.skin is not None and not options.cpu_skinning
                prepassed = prepass and self._in_pass(mesh)  # already in world space: the passthrough draws it
                prog = self._program_for(kind, skinned, prepassed, options, gp)
                if prog.glo not in ready:
                    self._frame_uniforms(prog, view_proj, options, kind, camera)
                    ready.add(prog.glo)
                self._draw_primitive(prog, (mi, mesh), gp, pose, options, index, kind, prepassed)
            if blend and pass_items:
                self.ctx.disable(moderngl.BLEND)
                self.ctx.fbo.depth_mask = True
        self.ctx.front_face = "ccw"

    def _blended(self, material: int | None) -> bool:
        return material is not None and self.model.materials[material].alpha_mode == "BLEND"

    def _draw_primitive(self, prog, indexed_mesh, gp: GpuPrimitive, pose: Pose, options: RenderOptions,
                        index: int, kind: str, prepassed: bool):
        mi, mesh = indexed_mesh
        skinned = mesh.skin is not None and not options.cpu_skinning
        if kind == "fast":
            heat = -1
            if options.heat_joint is not None and mesh.skin is not None:
                heat = int(self.skin_slot[mesh.skin][options.heat_joint])
            _set(prog, "u_heat_joint", heat if mesh.skin is not None else -1)
            _set(prog, "u_heat_map", options.heat_joint is not None)
            self._set_material(prog, gp.material)
        elif kind == "pbr":
            mat = self.model.materials[gp.material] if gp.material is not None else None
            self._cull(mat)
            pbr.set_material(prog, mat, self._material_textures(gp.material))
        if prepassed:
            pass  # world space already
        elif skinned:
            self.palettes[mesh.skin].bind(prog, 0)
        else:
            model_matrix = np.eye(4) if (options.cpu_skinning and mesh.skin is not None) \
                else pose.world[index, mesh.node]
            _set_matrix(prog, "u_model", model_matrix)
        if not prepassed and not options.cpu_skinning:
            self._bind_morph(prog, mi, gp)
        if kind == "caster" and gp.vertex_count > SPLAT_VERTICES:
            points = gp.skinned_points_vao(self.ctx, prog) if prepassed else gp.vao(self.ctx, prog, indexed=False)
            self.ctx.point_size = 2.0
            points.render(moderngl.POINTS, vertices=gp.vertex_count)
            return
        vao = gp.skinned_draw_vao(self.ctx, prog) if prepassed else gp.vao(self.ctx, prog)
        mat = self.model.materials[gp.material] if gp.material is not None else None
        if kind == "pbr" and mat is not None and mat.double_sided and mat.alpha_mode != "BLEND":
            # front faces first, then back faces behind them fail the depth test before shading
            self.ctx.enable(moderngl.CULL_FACE)
            self.ctx.cull_face = "back"
            vao.render(moderngl.TRIANGLES, vertices=gp.index_count)
            self.ctx.cull_face = "front"
            vao.render(moderngl.TRIANGLES, vertices=gp.index_count)
            self.ctx.cull_face = "back"
            return
        vao.render(moderngl.TRIANGLES, vertices=gp.index_count)

    def _cpu_skin_into_buffers(self, pose: Pose, options: RenderOptions, index: int):
        """The CPU reference path: morph and skin on the CPU (anim.deform) and draw the result as static
        geometry (a rigid mesh's morphed vertices stay in its node's space: the draw applies its matrix)."""
        weights = None if pose.morph_weights is None else pose.morph_weights[index:index + 1]
        one = Pose(local=None, world=pose.world[index:index + 1], morph_weights=weights,
                   palettes=[p[None] for p in self.skin_palettes(pose, index)])  # the model's skins, the figure's
        deformer = Deformer(self.model, one, skinning=options.skinning, max_influences=options.max_influences)
        for mesh, prims in self.meshes:
            if mesh.skin is None and not mesh.target_count:
                continue
            for gp in prims:
                d = deformer.primitive(mesh, gp.source, normals=True, tangents=True, node_space=True)
                t = None if d.tangents is None else d.tangents[0]
                gp.vbo.write(interleave(gp.source, positions=d.positions[0], normals=d.normals[0],
                                        tangents=t).tobytes())
        self._cpu_dirty = True

    def _cull(self, mat):
        # glTF's single-sided default: cull back faces (half the fragments on closed meshes)
        if mat is not None and mat.double_sided:
            self.ctx.disable(moderngl.CULL_FACE)
        else:
            self.ctx.enable(moderngl.CULL_FACE)

    def _set_material(self, prog, material: int | None):
        mat = self.model.materials[material] if material is not None else None
        self._cull(mat)
        factor = mat.base_color_factor if mat is not None else (0.8, 0.8, 0.8, 1.0)
        _set(prog, "u_base_color", tuple(map(float, factor)))
        tex = self._material_textures(material).get("u_base_tex")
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
        return [v[:, :3].copy() for v in self.capture_vertices(pose, options, index)]

    def capture_vertices(self, pose: Pose, options: RenderOptions, index: int = 0) -> list[np.ndarray]:
        """What the vertex shaders compute per drawn primitive (transform feedback): (V, 6) world
        positions and normals, (V, 10) with the tangents (xyz, handedness w) where there are any."""
        self._restore_bind_vertices()
        self.upload_palettes(pose, options.skinning, index)
        self.upload_morph_weights(pose, index)
        self._skinning_pass(options, pose, index)
        out = []
        for mi, (mesh, prims) in enumerate(self.meshes):
            if self._in_pass(mesh):
                out += [np.frombuffer(gp.skinned_vbo.read(), np.float32).reshape(-1, gp.captured_floats).copy()
                        for gp in prims]
                continue
            for gp in prims:
                static = self.program(options.skinning, False, capture=True, extra=gp.defines)
                _set_matrix(static, "u_model", pose.world[index, mesh.node])
                self._bind_morph(static, mi, gp)
                buf = self.ctx.buffer(reserve=gp.vertex_count * 4 * gp.captured_floats)
                gp.vao(self.ctx, static, indexed=False).transform(buf, moderngl.POINTS,
                                                                  vertices=gp.vertex_count)
                out.append(np.frombuffer(buf.read(), np.float32).reshape(-1, gp.captured_floats).copy())
                buf.release()
        return out

    def release(self):
        """Every GL object of this renderer; safe to call twice (the second finds nothing)."""
        for _, prims in self.meshes:
            for gp in prims:
                gp.release()
        self.meshes = []
        for obj in (self.textures, self._studio, self._shadow, self.grid, self.bones,
                    *self.palettes, *self.morph_weights.values()):
            if obj is not None:
                obj.release()
        self.palettes, self.morph_weights = [], {}
        self.textures = self.grid = self.bones = self._studio = self._shadow = None
        if self._own_programs:
            self.programs.release()


class _BlendOrder:
    """Where each blended primitive is, to draw them back to front: its bind-pose centre, moved
    by its mesh node (static) or by the joint that carries most of its weight (skinned)."""

    def __init__(self, points: dict[int, tuple[np.ndarray, int | None, int]]):
        self.points = points

    def back_to_front(self, pose: Pose, index: int, eye: np.ndarray, keys: list[int]) -> list[int]:
        dist = []
        for key in keys:
            centre, skin, joint_or_node = self.points[key]
            m = pose.palettes[skin][index, joint_or_node] if skin is not None else pose.world[index, joint_or_node]
            dist.append(float(np.linalg.norm(m[:3, :3] @ centre + m[:3, 3] - eye)))
        return list(np.argsort(dist)[::-1])


def _blend_sort_points(meshes, model) -> _BlendOrder:
    points = {}
    for mesh, prims in meshes:
        for gp in prims:
            if gp.material is None or model.materials[gp.material].alpha_mode != "BLEND":
                continue
            src = gp.source
            centre = src.positions.mean(axis=0)
            if mesh.skin is not None and src.joints is not None:
                totals = np.bincount(src.joints.reshape(-1), src.weights.reshape(-1))
                points[id(gp)] = (centre, mesh.skin, int(np.argmax(totals)))
            else:
                points[id(gp)] = (centre, None, mesh.node)
    return _BlendOrder(points)
