"""The PBR look's GPU side: the studio's textures, each material's textures and uniforms.

Texture units: 0 palette (skinned.vert), 1 base colour, 2 metallic-roughness, 3 normal,
4 occlusion, 5 emissive, 6 environment, 7 BRDF LUT.
"""

from __future__ import annotations

import moderngl
import numpy as np

from ..model import Material
from . import environment
from .gpu_mesh import upload_texture

SLOTS = (  # (Material field, sampler, unit, define); colour images are decoded from sRGB in pbr.frag
    ("base_color_texture", "u_base_tex", 1, "HAS_BASE_TEX"),
    ("metallic_roughness_texture", "u_mr_tex", 2, "HAS_MR_TEX"),
    ("normal_texture", "u_normal_tex", 3, "HAS_NORMAL_TEX"),
    ("occlusion_texture", "u_occlusion_tex", 4, "HAS_OCCLUSION_TEX"),
    ("emissive_texture", "u_emissive_tex", 5, "HAS_EMISSIVE_TEX"),
)
TONE_MAPS = ("neutral", "aces")
DEFAULT_MATERIAL = Material(name="default")  # glTF's: white, metallic 1, roughness 1


ENV_RANGE = 8.0  # the brightest radiance the 8-bit environment keeps (the key softbox is 5)


def encode_environment(image: np.ndarray) -> np.ndarray:
    """(H, W, 3) linear HDR -> (H, W, 4) uint8 holding sqrt(L / ENV_RANGE): 8 bits spent mostly on
    the dim walls, and a smooth encoding, so the sampler's filtering stays free of the blotches a
    per-texel exponent (RGBM) leaves between texels of different exponents."""
    c = np.sqrt(np.clip(np.asarray(image, np.float32) / ENV_RANGE, 0.0, 1.0))
    out = np.full(c.shape[:2] + (4,), 255, np.uint8)
    out[..., :3] = np.rint(c * 255)
    return out


class StudioTextures:
    """The environment chain, the BRDF LUT and the SH coefficients on the GPU."""

    def __init__(self, ctx: moderngl.Context):
        env = environment.studio()
        # RGBA8 textures: llvmpipe's fast filtering path (a float texture costs several times more
        # per fetch); the HDR environment square-root encoded, the LUT in rg.
        h, w = env.levels[0].shape[:2]
        self.env = ctx.texture((w, h), 4, encode_environment(env.levels[0]).tobytes())
        self.env.build_mipmaps(0, len(env.levels) - 1)
        for k, level in enumerate(env.levels[1:], 1):
            self.env.write(encode_environment(level).tobytes(), level=k)
        self.env.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        self.env.repeat_x, self.env.repeat_y = True, False
        self.lod_max = float(len(env.levels) - 1)
        size = env.lut.shape[0]
        lut = np.zeros((size, size, 4), np.uint8)
        lut[..., :2] = np.clip(np.rint(env.lut.astype(np.float32) * 255), 0, 255)
        self.lut = ctx.texture((size, size), 4, lut.tobytes())
        self.lut.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self.lut.repeat_x = self.lut.repeat_y = False
        self.sh = np.ascontiguousarray(env.sh, np.float32)
        self.key_direction = np.asarray(env.key_direction, np.float64)

    def bind(self, prog: moderngl.Program):
        if "u_env" in prog:
            prog["u_env"].value = 6
            self.env.use(6)
        if "u_brdf_lut" in prog:
            prog["u_brdf_lut"].value = 7
            self.lut.use(7)
        if "u_sh" in prog:
            prog["u_sh"].write(self.sh.tobytes())
        if "u_env_lod_max" in prog:
            prog["u_env_lod_max"].value = self.lod_max

    def release(self):
        self.env.release()
        self.lut.release()


class MaterialTextures:
    """Every material's textures, uploaded once per image however many share it.

    All plain RGBA8, sRGB ones included (decoded in the shader): one mipmap-building path for
    every texture (llvmpipe compiles one per format at first use, ~70 ms), and its fast filtering."""

    def __init__(self, ctx: moderngl.Context, materials: list[Material], max_size: int | None = None):
        self.ctx, self.max_size = ctx, max_size
        self._uploaded: dict[int, moderngl.Texture] = {}
        self._keep = []  # the images, so their ids stay theirs
        try:
            self.per_material = [self._material(m) for m in materials]
        except BaseException:  # a bad image half-way: what was uploaded goes with it
            self.release()
            raise

    def _material(self, m: Material) -> dict[str, moderngl.Texture]:
        out = {}
        for field, sampler, _, _ in SLOTS:
            image = getattr(m, field)
            if image is None:
                continue
            if id(image) not in self._uploaded:
                self._keep.append(image)
                self._uploaded[id(image)] = upload_texture(self.ctx, image, self.max_size)
            out[sampler] = self._uploaded[id(image)]
        return out

    def release(self):
        for t in self._uploaded.values():
            t.release()
        self._uploaded.clear()


def material_defines(m: Material | None, textures: dict, tone_map: str) -> dict:
    """The pbr.frag variant a material needs."""
    m = m or DEFAULT_MATERIAL
    defines = {define: True for _, sampler, _, define in SLOTS if sampler in textures}
    if m.alpha_mode == "MASK":
        defines["ALPHA_MASK"] = True
    if m.double_sided:
        defines["DOUBLE_SIDED"] = True
    if m.unlit:
        defines["UNLIT"] = True
    defines["TONE_ACES" if tone_map == "aces" else "TONE_NEUTRAL"] = True
    return defines


def set_material(prog: moderngl.Program, m: Material | None, textures: dict):
    """The material's factors and textures into ``prog`` (a pbr.frag program)."""
    m = m or DEFAULT_MATERIAL
    emissive = tuple(float(e) * m.emissive_strength for e in m.emissive_factor)
    values = {"u_base_color": tuple(map(float, m.base_color_factor)), "u_metallic": float(m.metallic_factor),
              "u_roughness": float(m.roughness_factor), "u_emissive": emissive,
              "u_normal_scale": float(m.normal_scale), "u_occlusion_strength": float(m.occlusion_strength),
              "u_alpha_cutoff": float(m.alpha_cutoff), "u_opaque": m.alpha_mode != "BLEND"}
    for name, value in values.items():
        if name in prog:
            prog[name].value = value
    for _, sampler, unit, _ in SLOTS:
        tex = textures.get(sampler)
        if tex is not None and sampler in prog:
            prog[sampler].value = unit
            tex.use(unit)
