"""The crowd renderer: one instance looks like the single-character renderer's frame, every
instance of a grid shows up, and culling removes only what the camera cannot see."""

import numpy as np
import pytest

from viewer import resources
from viewer.anim.crowd_layout import CrowdLayout, cull, sphere, world_centers
from viewer.anim.crowd_scene import CrowdAnimation, CrowdShake
from viewer.anim.pose import evaluate
from viewer.io import load
from viewer.render.camera import OrbitCamera
from viewer.render.crowd_renderer import HeadlessCrowd
from viewer.render.headless import HeadlessView
from viewer.render.renderer import RenderOptions

SIZE = (320, 240)
BG = (0.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def model():
    return load(resources.bundled_character())


def crowd_animation(model, layout):
    none = CrowdShake(np.zeros(model.skeleton.joint_count), (0, 0, 0), (0, 0, 0), 0.0, 0.0)
    return CrowdAnimation(model.skeleton, model.skins[0], [model.clip("walk")], layout, none, 0.01)


def still_layout(positions):
    n = len(positions)
    z = np.zeros(n)
    return CrowdLayout(positions=np.asarray(positions, float), yaw=z, clip=np.zeros(n, int), phase=z,
                       speed=np.ones(n), shake_amplitude=z, shake_phase=z, shake_rate=np.ones(n))


def test_one_instance_matches_the_character_renderer(gl, model):
    opts = RenderOptions(grid=False, background=BG, look="fast")  # the crowd draws with the fast look
    camera = OrbitCamera(yaw=20, pitch=10).frame(*[np.array(v) for v in ([-0.6, 0, -0.6], [0.6, 1.8, 0.6])],
                                                  SIZE[0] / SIZE[1])
    anim = crowd_animation(model, still_layout([[0.0, 0.0, 0.0]]))
    t = float(anim.clip_times(0.4, np.array([0]))[0])
    crowd_view = HeadlessCrowd(model, SIZE, 1, samples=0, ctx=gl)
    crowd_view.draw(anim.palettes(0.4, np.array([0])), camera, opts)
    got = crowd_view.read_rgb().astype(int)
    crowd_view.release()
    single = HeadlessView(model, SIZE, samples=0, ctx=gl)
    want = single.render(evaluate(model.skeleton, model.skins, model.clip("walk"), [t]), camera, opts).astype(int)
    single.release()
    drawn = np.any(want > 0, axis=-1)
    assert drawn.mean() > 0.05
    assert np.mean(np.abs(got - want).max(axis=-1) > 24) < 0.005


def test_every_instance_of_a_grid_is_drawn_and_culling_drops_only_unseen_ones(gl, model):
    xs = np.array([-3.0, 0.0, 3.0])
    layout = still_layout([[x, 0.0, z] for z in (-3.0, 0.0, 3.0) for x in xs])
    anim = crowd_animation(model, layout)
    opts = RenderOptions(grid=False, background=BG)
    view = HeadlessCrowd(model, SIZE, 9, samples=0, ctx=gl)
    top = OrbitCamera(yaw=0, pitch=89).frame(np.array([-4.5, 0, -4.5]), np.array([4.5, 1.8, 4.5]), 4 / 3)
    runs = lambda occupied: int(np.sum(np.diff(occupied.astype(int)) == 1) + occupied[0])  # noqa: E731
    for near in (9, 4, 0):  # all full detail, some, all coarse: every instance is drawn
        view.draw(anim.palettes(0.0, np.arange(9)), top, opts, near=near)
        mask = np.any(view.read_rgb() > 0, axis=-1)
        assert runs(mask.any(axis=0)) == 3 and runs(mask.any(axis=1)) == 3  # three columns, three rows
    view.draw(anim.palettes(0.0, np.arange(9)), top, opts, near=9)
    fine = np.any(view.read_rgb() > 0, axis=-1)
    view.draw(anim.palettes(0.0, np.arange(9)), top, opts, near=0)
    coarse = np.any(view.read_rgb() > 0, axis=-1)
    assert np.mean(fine != coarse) < 0.01  # the coarse mesh covers nearly the same pixels
    # a close camera on one corner: culling keeps fewer, and the picture is the same without it
    close = OrbitCamera(yaw=30, pitch=20, target=np.array([3.0, 0.9, 3.0]), distance=3.0, near=0.05, far=50)
    vp = close.view_projection(SIZE[0] / SIZE[1])
    center, radius = sphere(*[np.array(v) for v in ([-0.6, 0, -0.6], [0.6, 1.8, 0.6])])
    visible = cull(vp, world_centers(layout, center), radius)
    assert 0 < len(visible) < 9
    view.draw(anim.palettes(0.0, visible), close, opts)
    culled = view.read_rgb().copy()
    view.draw(anim.palettes(0.0, np.arange(9)), close, opts)
    assert np.array_equal(culled, view.read_rgb())
    assert np.any(culled > 0)
    view.release()


def test_a_model_with_tangents_and_eight_influences_draws_as_the_character_renderer(gl, tmp_path):
    """The crowd reads the same vertex records: their stride past the weights (JOINTS_1 / WEIGHTS_1,
    the file's tangents) must be skipped, not read as the next vertex."""
    from tests.render.models import tangent_chain_model
    from viewer.anim.bounds import animated_bounds

    tangent_chain_model(tmp_path / "chain.glb")
    chain = load(tmp_path / "chain.glb")
    prim = chain.meshes[0].primitives[0]
    assert prim.tangents is not None and prim.influences == 8
    clip = chain.clips[0]
    opts = RenderOptions(grid=False, background=BG, look="fast")
    lo, hi = animated_bounds(chain, clip)
    camera = OrbitCamera(yaw=20, pitch=10).frame(lo, hi, SIZE[0] / SIZE[1])
    none = CrowdShake(np.zeros(chain.skeleton.joint_count), (0, 0, 0), (0, 0, 0), 0.0, 0.0)
    anim = CrowdAnimation(chain.skeleton, chain.skins[0], [clip], still_layout([[0.0, 0.0, 0.0]]), none, 0.01)
    t = float(anim.clip_times(0.4, np.array([0]))[0])
    crowd_view = HeadlessCrowd(chain, SIZE, 1, samples=0, ctx=gl)
    crowd_view.draw(anim.palettes(0.4, np.array([0])), camera, opts)
    got = crowd_view.read_rgb().astype(int)
    crowd_view.release()
    pose = evaluate(chain.skeleton, chain.skins, clip, [t])
    pose.morph_weights = np.zeros_like(pose.morph_weights)  # the crowd does not morph
    single = HeadlessView(chain, SIZE, samples=0, ctx=gl)
    want = single.render(pose, camera, opts).astype(int)
    single.release()
    drawn = np.any(want > 0, axis=-1)
    assert drawn.mean() > 0.003
    assert np.mean(np.abs(got - want).max(axis=-1) > 24) < 0.1 * drawn.mean()
