"""The file's tangents: morphed, skinned (LBS / DQS) and placed on the GPU exactly as the CPU
reference does, and used by the PBR look's normal mapping instead of screen-space frames."""

import io

import numpy as np
import pytest

from tests.conftest import shared_model
from tests.render.models import tangent_chain_model
from tests.render.test_gpu_skinning import drawn_primitives
from viewer.anim.morph import morph_tangents
from viewer.anim.pose import evaluate
from viewer.anim.skinning import dual_quaternions, limit_influences, skin_tangents, skin_tangents_dqs
from viewer.io import load
from viewer.io.gltf_writer import GltfWriter
from viewer.render.headless import HeadlessView
from viewer.render.renderer import RenderOptions


def reference_tangents(model, pose, options):
    out = []
    for mesh, prim, w in drawn_primitives(model, pose):
        t = morph_tangents(prim, w)
        if mesh.skin is None:
            m = pose.world[0, mesh.node, :3, :3]
            xyz = t[:, :3] @ m.T
            hand = t[:, 3:] * np.sign(np.linalg.det(m))
            out.append(np.concatenate([xyz / np.linalg.norm(xyz, axis=1, keepdims=True), hand], axis=1))
            continue
        j, wt = limit_influences(prim.joints, prim.weights, options.max_influences)
        pal = pose.palettes[mesh.skin][0]
        out.append(skin_tangents_dqs(t, j, wt, dual_quaternions(pal)) if options.skinning == "dqs"
                   else skin_tangents(t, j, wt, pal))
    return out


def captured_tangents(gl, model, pose, options):
    view = HeadlessView(model, (32, 32), samples=0, ctx=gl)
    try:
        got = view.renderer.capture_vertices(pose, options)
    finally:
        view.release()
    assert all(g.shape[1] == 10 for g in got)
    t = np.concatenate([g[:, 6:] for g in got])
    return np.concatenate([t[:, :3] / np.linalg.norm(t[:, :3], axis=1, keepdims=True), t[:, 3:]], axis=1)


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    path = tmp_path_factory.mktemp("tangent") / "chain.glb"
    tangent_chain_model(path)
    return load(path)


def test_tangents_are_read_with_unit_xyz_and_a_sign():
    model = load(shared_model("gltf/khronos/AnimatedMorphCube/AnimatedMorphCube.gltf"))
    prim = model.meshes[0].primitives[0]
    assert prim.tangents.shape == (prim.vertex_count, 4)
    np.testing.assert_allclose(np.linalg.norm(prim.tangents[:, :3], axis=1), 1.0, atol=1e-6)
    assert set(np.unique(prim.tangents[:, 3])) <= {-1.0, 1.0}
    assert prim.targets.tangents.shape == (2, prim.vertex_count, 3)
    from viewer.cli.info import summarize

    assert summarize(model)["meshes"][0]["primitives"][0]["tangents"] is True


@pytest.mark.parametrize("skinning", ["lbs", "dqs"])
def test_morphed_skinned_tangents_gpu_equal_cpu(gl, chain, skinning):
    prim = chain.meshes[0].primitives[0]
    assert prim.tangents is not None and prim.targets.tangents is not None and prim.influences == 8
    options = RenderOptions(skinning=skinning)
    for time in (0.0, 0.37, 0.9):
        pose = evaluate(chain.skeleton, chain.skins, chain.clips[0], [time])
        got = captured_tangents(gl, chain, pose, options)
        want = np.concatenate(reference_tangents(chain, pose, options))
        assert np.abs(got[:, :3] - want[:, :3]).max() < 1e-5
        assert np.array_equal(got[:, 3], want[:, 3])
        # the deltas and the skinning both matter: the bind-pose tangents are far from these
        assert np.abs(got[:, :3] - prim.tangents[:, :3]).max() > 0.05
    # every joint mirrored (x -> -x): the handedness flips on the GPU as in the reference
    pose = evaluate(chain.skeleton, chain.skins, chain.clips[0], [0.37])
    pose.palettes[0] = np.diag([-1.0, 1.0, 1.0, 1.0]) @ pose.palettes[0]
    got = captured_tangents(gl, chain, pose, options)
    want = np.concatenate(reference_tangents(chain, pose, options))
    assert np.abs(got[:, :3] - want[:, :3]).max() < 1e-5
    assert np.array_equal(got[:, 3], want[:, 3])
    assert np.array_equal(want[:, 3], -prim.tangents[:, 3])


def test_morphed_static_tangents_gpu_equal_cpu(gl):
    model = load(shared_model("gltf/khronos/AnimatedMorphCube/AnimatedMorphCube.gltf"))
    pose = evaluate(model.skeleton, model.skins, model.clips[0], [0.8])
    got = captured_tangents(gl, model, pose, RenderOptions())
    want = np.concatenate(reference_tangents(model, pose, RenderOptions()))
    assert np.abs(got[:, :3] - want[:, :3]).max() < 1e-5
    assert np.array_equal(got[:, 3], want[:, 3])


def normal_mapped_quad(path, tangent=None):
    """A unit quad facing +Z with UVs along +x / -y and a normal map tilted toward +u; with
    ``tangent`` (x, y, z, w) every vertex gets it as TANGENT, else the file has none."""
    from PIL import Image

    w = GltfWriter()
    pos = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    uv = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)
    up = np.tile([[0, 0, 1.0]], (4, 1)).astype(np.float32)
    attrs = {"POSITION": w.accessor(pos, min_max=True), "NORMAL": w.accessor(up), "TEXCOORD_0": w.accessor(uv)}
    if tangent is not None:
        attrs["TANGENT"] = w.accessor(np.tile([tangent], (4, 1)).astype(np.float32))
    png = io.BytesIO()
    Image.new("RGB", (4, 4), (int(255 * (0.5 + 0.5 * 0.6)), 128, int(255 * (0.5 + 0.5 * 0.8)))).save(png, "PNG")
    mat = w.material("tilted", normal_png=png.getvalue())
    mesh = w.mesh([{"attributes": attrs, "indices": w.accessor(np.array([0, 1, 2, 0, 2, 3], np.uint32)),
                    "material": mat}])
    w.scene([w.node("quad", mesh=mesh)])
    w.save_glb(path)
    return load(path)


def test_normal_maps_follow_the_files_tangents(gl, tmp_path):
    """Tangents along +u give the screen-space frame's image; turned a quarter about the normal,
    the map's tilt turns with them."""
    from viewer.render.camera import OrbitCamera

    images = []
    for i, tangent in enumerate((None, (1.0, 0.0, 0.0, 1.0), (0.0, 1.0, 0.0, 1.0))):
        model = normal_mapped_quad(tmp_path / f"quad{i}.glb", tangent)
        assert (model.meshes[0].primitives[0].tangents is None) == (tangent is None)
        cam = OrbitCamera(yaw=0.0, pitch=0.0).frame(np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 0.0]), 1.0)
        pose = evaluate(model.skeleton, model.skins, None, [0.0])
        view = HeadlessView(model, (96, 96), samples=0, ctx=gl)
        try:
            images.append(view.render(pose, cam, RenderOptions(shadow=False)).astype(int))
        finally:
            view.release()
    screen, along_u, turned = images
    assert (np.abs(screen - along_u).max(2) > 6).mean() < 0.01
    assert (np.abs(screen - turned).max(2) > 6).mean() > 0.3


def test_the_three_drawing_paths_agree_with_tangents(gl, chain):
    """The pass + passthrough, the draw's own vertex shader and the CPU path all carry the
    tangents in their vertex layouts (a wrong stride would scramble the image): the chain has a
    normal map, so the PBR programs read them."""
    from tests.render.test_cpu_vs_gpu_images import FRACTION, PIXEL
    from viewer.anim.bounds import animated_bounds
    from viewer.render.camera import OrbitCamera

    clip = chain.clips[0]
    lo, hi = animated_bounds(chain, clip)
    cam = OrbitCamera().frame(lo, hi, 4 / 3)
    pose = evaluate(chain.skeleton, chain.skins, clip, [0.41 * clip.duration])
    view = HeadlessView(chain, (320, 240), samples=0, ctx=gl)
    try:
        images = [view.render(pose, cam, RenderOptions(**o), ground=(lo, hi))
                  for o in ({}, {"skin_pass": "direct"}, {"cpu_skinning": True})]
        programs = [p for p in view.renderer.programs._cache.values() if "in_tangent" in p]
    finally:
        view.release()
    assert len(programs) >= 2  # the passthrough and the direct draw both read the tangents
    for other in images[1:]:
        assert (np.abs(images[0].astype(int) - other.astype(int)).max(2) > PIXEL).mean() <= FRACTION


def test_dqs_flips_the_handedness_of_a_mirrored_joint():
    """A joint scaled by -1 along x: the bitangent b = cross(n, t) * w must follow the surface
    (M b) under DQS as under LBS."""
    pal = np.diag([-1.0, 1.0, 1.0, 1.0])[None]
    t = np.array([[0.0, 0.0, 1.0, 1.0]])
    n = np.array([[1.0, 0.0, 0.0]])
    b = np.cross(n, t[:, :3]) * t[:, 3:]
    joints, weights = np.zeros((1, 4), int), np.array([[1.0, 0, 0, 0]])
    lbs = skin_tangents(t, joints, weights, pal)
    dqs = skin_tangents_dqs(t, joints, weights, dual_quaternions(pal))
    for skinned in (lbs, dqs):
        n2 = np.array([[-1.0, 0.0, 0.0]])  # the skinned normal (cofactor, kept facing out)
        np.testing.assert_allclose(np.cross(n2, skinned[:, :3]) * skinned[:, 3:], b @ pal[0, :3, :3].T, atol=1e-12)


def test_tangents_without_normals_or_of_the_wrong_shape_are_ignored(tmp_path):
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    up = np.tile([[0, 0, 1.0]], (3, 1))
    for name, attrs in (("no_normals", {"TANGENT": np.tile([[1.0, 0, 0, 1]], (3, 1))}),
                        ("vec3", {"NORMAL": up, "TANGENT": np.tile([[1.0, 0, 0]], (3, 1))})):
        w = GltfWriter()
        prim = {"attributes": {"POSITION": w.accessor(pos, min_max=True),
                               **{k: w.accessor(v.astype(np.float32)) for k, v in attrs.items()}}}
        w.scene([w.node("m", mesh=w.mesh([prim]))])
        w.save_glb(tmp_path / f"{name}.glb")
        model = load(tmp_path / f"{name}.glb")
        assert model.meshes[0].primitives[0].tangents is None
        assert any("TANGENT has shape" in m for m in model.warnings) == (name == "vec3")
