"""The shader's skinned positions equal the CPU reference (captured by transform feedback)."""

import numpy as np
import pytest

from tests.conftest import shared_model
from tests.render.models import chain_model
from viewer import resources
from viewer.anim.morph import morph_primitive
from viewer.anim.pose import evaluate
from viewer.anim.skinning import cpu_skin, cpu_skin_dqs, dual_quaternions, limit_influences
from viewer.anim.transform import transform_points
from viewer.io import load
from viewer.render.headless import HeadlessView
from viewer.render.renderer import RenderOptions

REL = 1e-5  # relative to the model's extent


def drawn_primitives(model, pose):
    """(mesh, primitive, its morph weights or None) for every primitive the renderer draws, in
    the order its capture returns them."""
    layout = model.skeleton.morph
    for mesh in model.meshes:
        if not mesh.in_scene:
            continue
        w = pose.morph_weights[0, layout.slots(mesh.node)] if mesh.target_count else None
        for prim in mesh.primitives:
            yield mesh, prim, w


def reference(model, pose, options):
    """The CPU reference's world positions: morph, then skin (or place by the node)."""
    out = []
    for mesh, prim, w in drawn_primitives(model, pose):
        p, _ = morph_primitive(prim, w)
        if mesh.skin is None:
            out.append(transform_points(pose.world[0, mesh.node], p))
            continue
        j, wt = limit_influences(prim.joints, prim.weights, options.max_influences)
        if options.skinning == "dqs":
            p, _ = cpu_skin_dqs(p, j, wt, dual_quaternions(pose.palettes[mesh.skin][0]))
        else:
            p, _ = cpu_skin(p, j, wt, pose.palettes[mesh.skin][0])
        out.append(p)
    return out


def compare(gl, model, clip, time, options, palette="auto", pose=None):
    """GPU (transform feedback) equals the CPU reference within REL of the model's extent; the
    reference's positions are returned."""
    pose = pose or evaluate(model.skeleton, model.skins, clip, [time])
    view = HeadlessView(model, (32, 32), samples=0, palette=palette, ctx=gl)
    try:
        got = view.renderer.capture_positions(pose, options)
    finally:
        view.release()
    want = reference(model, pose, options)
    assert len(got) == len(want)
    scale = max(float(np.abs(np.concatenate(want)).max()), 1e-6)
    for g, r in zip(got, want, strict=True):
        assert np.abs(g).max() > 0, "transform feedback returned zeros"
        err = np.abs(g - r).max()
        assert err <= REL * scale, f"max error {err} vs allowed {REL * scale}"
    return want


@pytest.mark.parametrize("time", [0.0, 0.37, 1.1])
@pytest.mark.parametrize("clip", ["idle", "walk", "ride", "wave", "jump"])
def test_bundled_character_gpu_equals_cpu(gl, clip, time):
    model = load(resources.bundled_character())
    compare(gl, model, model.clip(clip), time, RenderOptions())


@pytest.mark.parametrize("skinning", ["lbs", "dqs"])
@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_modes_and_influence_limits_match_their_cpu_reference(gl, skinning, k):
    model = load(resources.bundled_character())
    compare(gl, model, model.clip("walk"), 0.5, RenderOptions(skinning=skinning, max_influences=k))


@pytest.mark.parametrize("rel", ["khronos/CesiumMan.glb", "khronos/RiggedFigure.glb",
                                 "khronos/RiggedSimple.glb", "khronos/SimpleSkin.gltf",
                                 "khronos/BoxAnimated.glb",
                                 "asset-generator/Animation_Skin/Animation_Skin_05.gltf",
                                 "asset-generator/Animation_Skin/Animation_Skin_06.gltf",
                                 "asset-generator/Animation_Skin/Animation_Skin_08.gltf"])
def test_shared_models_gpu_equals_cpu(gl, rel):
    model = load(shared_model(f"gltf/{rel}"))
    clip = model.clips[0] if model.clips else None
    for t in (0.0, 0.6):
        compare(gl, model, clip, t, RenderOptions())
        compare(gl, model, clip, t, RenderOptions(skinning="dqs"))


@pytest.mark.parametrize("palette", ["ubo", "texture"])
def test_more_than_300_joints(gl, tmp_path, palette):
    path = tmp_path / "chain.glb"
    chain_model(320, path=path)
    model = load(path)
    assert len(model.skins[0].joints) == 320
    compare(gl, model, model.clips[0], 0.8, RenderOptions(), palette=palette)


def test_palette_storage_follows_the_gl_limits(gl, tmp_path):
    from viewer.render.palette import choose_storage, max_ubo_vec4s

    limit = max_ubo_vec4s(gl) // 4
    assert choose_storage(gl, limit) == "ubo"
    assert choose_storage(gl, limit + 1) == "texture"
    path = tmp_path / "big.glb"
    chain_model(limit + 7, path=path)
    model = load(path)
    view = HeadlessView(model, (32, 32), samples=0, ctx=gl)
    assert view.renderer.storage == "texture"
    view.release()
    compare(gl, model, model.clips[0], 1.0, RenderOptions())
