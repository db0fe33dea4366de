"""The shader's morphed (then skinned) positions equal the CPU reference, by transform feedback:
morph targets on rigid and skinned meshes, eight influences, every influence limit."""

import numpy as np
import pytest

from tests.conftest import shared_model
from tests.render.models import morph_chain_model
from tests.render.test_gpu_skinning import compare, reference
from viewer.anim.pose import evaluate
from viewer.anim.skinning import cpu_skin, limit_influences
from viewer.io import load
from viewer.render.headless import HeadlessView
from viewer.render.renderer import RenderOptions


@pytest.mark.parametrize("rel", ["khronos/SimpleMorph/SimpleMorph.gltf",
                                 "khronos/AnimatedMorphCube/AnimatedMorphCube.gltf",
                                 "threejs/Horse.glb", "threejs/RobotExpressive.glb"])
def test_shared_morph_models_gpu_equals_cpu(gl, rel):
    model = load(shared_model(f"gltf/{rel}"))
    clip = model.clips[0]
    for t in (0.0, 0.31 * clip.duration, 0.77 * clip.duration):
        compare(gl, model, clip, t, RenderOptions())


def test_robot_faces_by_hand_gpu_equals_cpu(gl):
    """Weights set by hand (the panel's sliders) reach the shader: all three of the Head's targets."""
    model = load(shared_model("gltf/threejs/RobotExpressive.glb"))
    pose = evaluate(model.skeleton, model.skins, model.clips[0], [0.5])
    pose.morph_weights = np.array([[0.9, 0.6, 0.3]])
    moved = compare(gl, model, None, 0.0, RenderOptions(), pose=pose)
    pose.morph_weights = np.zeros((1, 3))
    still = reference(model, pose, RenderOptions())
    assert max(float(np.abs(a - b).max()) for a, b in zip(moved, still, strict=True)) > 0.01


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    path = tmp_path_factory.mktemp("morph") / "chain.glb"
    morph_chain_model(path)
    return load(path)


@pytest.mark.parametrize("skinning", ["lbs", "dqs"])
@pytest.mark.parametrize("k", [1, 4, 5, 8])
def test_skinned_morphed_eight_influences_gpu_equals_cpu(gl, chain, skinning, k):
    assert chain.meshes[0].primitives[0].influences == 8
    for t in (0.0, 0.23, 0.7):
        compare(gl, chain, chain.clips[0], t, RenderOptions(skinning=skinning, max_influences=k))


def test_eight_influences_differ_from_the_four_largest(chain):
    """The test above would not notice a shader that dropped influences 5-8: they matter here."""
    pose = evaluate(chain.skeleton, chain.skins, chain.clips[0], [0.7])
    prim = chain.meshes[0].primitives[0]
    eight = cpu_skin(prim.positions, prim.joints, prim.weights, pose.palettes[0][0])[0]
    four = cpu_skin(prim.positions, *limit_influences(prim.joints, prim.weights, 4), pose.palettes[0][0])[0]
    assert np.abs(eight - four).max() > 1e-3


@pytest.mark.parametrize("rel", ["threejs/Horse.glb", "skinned chain"])
def test_prepass_direct_and_cpu_images_agree(gl, chain, rel):
    """The three drawing paths of a morphed mesh (the pass + passthrough, the draw's own vertex
    shader, the CPU path) give the same image (the tolerance of test_cpu_vs_gpu_images)."""
    from tests.render.test_cpu_vs_gpu_images import FRACTION, PIXEL
    from viewer.anim.bounds import animated_bounds
    from viewer.render.camera import OrbitCamera

    model = chain if rel == "skinned chain" else load(shared_model(f"gltf/{rel}"))
    clip = model.clips[0]
    lo, hi = animated_bounds(model, clip)
    cam = OrbitCamera().frame(lo, hi, 4 / 3)
    pose = evaluate(model.skeleton, model.skins, clip, [0.41 * clip.duration])
    view = HeadlessView(model, (320, 240), samples=0, ctx=gl)
    try:
        images = [view.render(pose, cam, RenderOptions(**o), ground=(lo, hi))
                  for o in ({}, {"skin_pass": "direct"}, {"cpu_skinning": True})]
        rest = evaluate(model.skeleton, model.skins, None, [0.0])
        rest.morph_weights = np.zeros((1, model.skeleton.morph.size))
        unmorphed = view.render(rest, cam, RenderOptions(), ground=(lo, hi))
    finally:
        view.release()
    for other in images[1:]:
        assert (np.abs(images[0].astype(int) - other.astype(int)).max(2) > PIXEL).mean() <= FRACTION
    assert (np.abs(images[0].astype(int) - unmorphed.astype(int)).max(2) > PIXEL).mean() > 0.005



def eight_equal_influences_model(path):
    """A square on eight joints, every vertex 1/8 on each: joint 7 only ever sits in slots 5-8."""
    from viewer.io.gltf_writer import GltfWriter

    w = GltfWriter()
    joints = [w.node(f"j{i}", translation=[0.0, 0.0, 0.0]) for i in range(8)]
    root = w.node("root", children=joints)
    g = np.linspace(-1.0, 1.0, 9)
    xs, ys = np.meshgrid(g, g)
    pos = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)], 1).astype(np.float32)
    quads = np.array([[r * 9 + c, r * 9 + c + 1, (r + 1) * 9 + c] for r in range(8) for c in range(8)]
                     + [[r * 9 + c + 1, (r + 1) * 9 + c + 1, (r + 1) * 9 + c] for r in range(8) for c in range(8)])
    n = len(pos)
    up = np.tile([[0, 0, 1.0]], (n, 1)).astype(np.float32)
    attrs = {"POSITION": w.accessor(pos, min_max=True), "NORMAL": w.accessor(up),
             "JOINTS_0": w.accessor(np.tile(np.arange(4, dtype=np.uint16), (n, 1))),
             "WEIGHTS_0": w.accessor(np.full((n, 4), 0.125, np.float32)),
             "JOINTS_1": w.accessor(np.tile(np.arange(4, 8, dtype=np.uint16), (n, 1))),
             "WEIGHTS_1": w.accessor(np.full((n, 4), 0.125, np.float32))}
    mesh = w.mesh([{"attributes": attrs, "indices": w.accessor(quads.astype(np.uint32).ravel())}])
    skin = w.skin(joints, np.tile(np.eye(4), (8, 1, 1)))
    w.scene([root, w.node("m", mesh=mesh, skin=skin)])
    w.save_glb(path)
    return load(path)


def test_the_heat_map_of_eight_influences_is_the_same_in_the_pass_and_the_draw(gl, tmp_path):
    """The passthrough reads influences 5-8 too: a joint weighted only there still shows."""
    from viewer.render.camera import OrbitCamera

    model = eight_equal_influences_model(tmp_path / "eight.glb")
    assert model.meshes[0].primitives[0].influences == 8
    cam = OrbitCamera().frame(np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 0.0]), 4 / 3)
    pose = evaluate(model.skeleton, model.skins, None, [0.0])
    joint = int(model.skins[0].joints[7])
    view = HeadlessView(model, (160, 120), samples=0, ctx=gl)
    try:
        heat = [view.render(pose, cam, RenderOptions(heat_joint=joint, skin_pass=p, look="fast"))
                for p in ("prepass", "direct")]
        plain = view.render(pose, cam, RenderOptions(look="fast"))
    finally:
        view.release()
    assert (np.abs(heat[1].astype(int) - plain.astype(int)).max(2) > 8).mean() > 0.2  # the draw shows it
    assert (np.abs(heat[0].astype(int) - heat[1].astype(int)).max(2) > 8).mean() <= 0.002  # so does the pass
