"""glTF's winding rule: a node whose world matrix mirrors (negative determinant) draws its
triangles clockwise, so a single-sided mirrored mesh still shows its front."""

import numpy as np

from viewer.anim.pose import evaluate
from viewer.io import load
from viewer.io.gltf_writer import GltfWriter
from viewer.render.camera import OrbitCamera
from viewer.render.headless import HeadlessView
from viewer.render.renderer import RenderOptions

BG = (0.0, 0.0, 0.0)


def quad_model(path, scale):
    w = GltfWriter()
    pos = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    up = np.tile([[0, 0, 1.0]], (4, 1)).astype(np.float32)
    prim = {"attributes": {"POSITION": w.accessor(pos, min_max=True), "NORMAL": w.accessor(up)},
            "indices": w.accessor(np.array([0, 1, 2, 0, 2, 3], np.uint32)), "material": w.material("grey")}
    w.scene([w.node("quad", mesh=w.mesh([prim]), scale=list(scale))])
    w.save_glb(path)
    return load(path)


def test_a_mirrored_single_sided_quad_still_shows_its_front(gl, tmp_path):
    cam = OrbitCamera(yaw=0.0, pitch=0.0).frame(np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 0.0]), 1.0)
    images = []
    for i, scale in enumerate(((1, 1, 1), (-1, 1, 1))):
        model = quad_model(tmp_path / f"quad{i}.glb", scale)
        assert not model.materials[0].double_sided
        view = HeadlessView(model, (64, 64), samples=0, ctx=gl)
        try:
            pose = evaluate(model.skeleton, model.skins, None, [0.0])
            images.append([view.render(pose, cam, RenderOptions(look=look, background=BG, grid=False, shadow=False))
                           .astype(int) for look in ("fast", "pbr")])
        finally:
            view.release()
    for plain, mirrored in zip(*images, strict=True):
        assert (plain.max(axis=2) > 10).mean() > 0.3  # the quad fills the middle
        # the mirror image of a symmetric, evenly lit quad: the same pixels up to the mirror
        assert (np.abs(plain - mirrored[:, ::-1]).max(axis=2) > 12).mean() < 0.02
