"""Hand-made glTF files exercising the PBR material model, written as real .glb files."""

from __future__ import annotations

import io

import numpy as np
import pygltflib as g
from PIL import Image

from viewer.io.gltf_writer import GltfWriter


def uv_sphere(radius: float = 0.4, rings: int = 24, segments: int = 32):
    """Positions, normals, uvs (u around, v down from the north pole) and triangles."""
    theta = np.linspace(0, np.pi, rings + 1)
    phi = np.linspace(0, 2 * np.pi, segments + 1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    n = np.stack([np.sin(t) * np.sin(p), np.cos(t), np.sin(t) * np.cos(p)], -1).reshape(-1, 3)
    uv = np.stack([p / (2 * np.pi), t / np.pi], -1).reshape(-1, 2)
    i, j = np.meshgrid(np.arange(rings), np.arange(segments), indexing="ij")
    a = i * (segments + 1) + j
    b = a + segments + 1
    tris = np.stack([np.stack([a, b, a + 1], -1), np.stack([a + 1, b, b + 1], -1)], 2).reshape(-1, 3)
    return (n * radius).astype(np.float32), n.astype(np.float32), uv.astype(np.float32), tris.astype(np.uint32)


def png(rgba: np.ndarray) -> bytes:
    out = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgba, np.uint8)).save(out, format="PNG")
    return out.getvalue()


def _texture(w: GltfWriter, rgba: np.ndarray) -> g.TextureInfo:
    view = w.buffer_view(png(rgba))
    w.doc.images.append(g.Image(bufferView=view, mimeType="image/png"))
    w.doc.textures.append(g.Texture(source=len(w.doc.images) - 1))
    return g.TextureInfo(index=len(w.doc.textures) - 1)


def material_grid(path, materials: list[dict], columns: int = 4, spacing: float = 1.0) -> None:
    """One sphere per material, in rows of ``columns`` on the XY plane facing +Z.

    Each dict: base (rgba), metallic, roughness, and optionally emissive (rgb), alpha_mode,
    alpha_cutoff, base_image / normal_image / mr_image / occlusion_image (RGBA uint8 arrays)."""
    w = GltfWriter()
    pos, nrm, uv, tris = uv_sphere()
    attrs = {"POSITION": w.accessor(pos, min_max=True), "NORMAL": w.accessor(nrm), "TEXCOORD_0": w.accessor(uv)}
    indices = w.accessor(tris.reshape(-1))
    nodes = []
    for k, spec in enumerate(materials):
        m = w.material(f"m{k}", spec.get("base", (1, 1, 1, 1)))
        mat = w.doc.materials[m]
        mat.pbrMetallicRoughness.metallicFactor = float(spec.get("metallic", 0.0))
        mat.pbrMetallicRoughness.roughnessFactor = float(spec.get("roughness", 0.5))
        if "emissive" in spec:
            mat.emissiveFactor = list(map(float, spec["emissive"]))
        mat.alphaMode = spec.get("alpha_mode", "OPAQUE")
        if "alpha_cutoff" in spec:
            mat.alphaCutoff = spec["alpha_cutoff"]
        if "base_image" in spec:
            mat.pbrMetallicRoughness.baseColorTexture = _texture(w, spec["base_image"])
        if "mr_image" in spec:
            mat.pbrMetallicRoughness.metallicRoughnessTexture = _texture(w, spec["mr_image"])
        if "normal_image" in spec:
            info = _texture(w, spec["normal_image"])
            mat.normalTexture = g.NormalMaterialTexture(index=info.index)
        if "occlusion_image" in spec:
            info = _texture(w, spec["occlusion_image"])
            mat.occlusionTexture = g.OcclusionTextureInfo(index=info.index)
        mesh = w.mesh([{"attributes": dict(attrs), "indices": indices, "material": m}])
        x, y = (k % columns - (columns - 1) / 2) * spacing, -(k // columns) * spacing
        nodes.append(w.node(f"sphere{k}", mesh=mesh, translation=[x, y, 0.0]))
    w.scene(nodes)
    w.save_glb(path)


def quad(path, normals: np.ndarray, normal_image: np.ndarray | None, mirror_u: bool = False) -> None:
    """A unit quad facing +Z (u right, v down as glTF's images run), per-vertex ``normals`` (3,)
    and optionally a normal map; ``mirror_u`` runs u right to left."""
    w = GltfWriter()
    pos = np.array([[-0.5, 0.5, 0], [0.5, 0.5, 0], [-0.5, -0.5, 0], [0.5, -0.5, 0]], np.float32)
    uv = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], np.float32)
    if mirror_u:
        uv[:, 0] = 1 - uv[:, 0]
    nrm = np.repeat((np.asarray(normals, float) / np.linalg.norm(normals))[None], 4, 0).astype(np.float32)
    tris = np.array([0, 2, 1, 1, 2, 3], np.uint32)
    m = w.material("quad", (0.8, 0.8, 0.8, 1))
    w.doc.materials[m].pbrMetallicRoughness.roughnessFactor = 0.35
    if normal_image is not None:
        info = _texture(w, normal_image)
        w.doc.materials[m].normalTexture = g.NormalMaterialTexture(index=info.index)
    attrs = {"POSITION": w.accessor(pos, min_max=True), "NORMAL": w.accessor(nrm), "TEXCOORD_0": w.accessor(uv)}
    mesh = w.mesh([{"attributes": attrs, "indices": w.accessor(tris), "material": m}])
    w.scene([w.node("quad", mesh=mesh)])
    w.save_glb(path)


def flat_normal_map(direction) -> np.ndarray:
    """A 4x4 normal map of one tangent-space direction (x right, y up in the image, z out)."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    rgba = np.empty((4, 4, 4), np.uint8)
    rgba[..., :3] = np.rint((d * 0.5 + 0.5) * 255)
    rgba[..., 3] = 255
    return rgba
