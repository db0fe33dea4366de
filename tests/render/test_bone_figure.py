"""The bone figure a mesh-less skeleton (BVH) is drawn with: its geometry, and that the GPU poses it."""

import numpy as np
import pytest

from tests.conftest import shared_model
from viewer.anim.pose import evaluate
from viewer.io import load
from viewer.render.bone_figure import _icosphere, bone_figure
from viewer.render.headless import HeadlessView
from viewer.render.renderer import RenderOptions


@pytest.fixture(scope="module")
def mocap():
    return load(shared_model("bvh/01_01.bvh"))


def test_faces_wind_outward_and_every_vertex_follows_one_joint(mocap):
    prim, skin = bone_figure(mocap.skeleton)
    tri = prim.positions[prim.indices].reshape(-1, 3, 3).astype(np.float64)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area = np.linalg.norm(n, axis=1)
    # each face's stored normal agrees with its counter-clockwise winding (culling keeps the outside)
    stored = prim.normals[prim.indices].reshape(-1, 3, 3).mean(axis=1)
    solid = area > 1e-10
    assert np.all(np.sum(n[solid] * stored[solid], axis=1) > 0)
    assert np.all(prim.weights[:, 0] == 1) and np.all(prim.weights[:, 1:] == 0)
    assert len(skin.joints) == mocap.skeleton.joint_count
    assert set(np.unique(prim.joints[:, 0])) <= set(range(mocap.skeleton.joint_count))


def test_icosphere_is_closed_and_outward():
    v, f = _icosphere()
    assert v.shape == (42, 3) and f.shape == (80, 3)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    assert np.all(np.sum(n * v[f].mean(axis=1), axis=1) > 0)


def test_bones_span_their_joints_in_the_rest_pose(mocap):
    prim, _ = bone_figure(mocap.skeleton)
    world = evaluate(mocap.skeleton, [], None, [0.0]).world[0, :, :3, 3]
    lo, hi = prim.positions.min(0), prim.positions.max(0)
    assert np.all(lo <= world.min(0) + 1e-5) and np.all(hi >= world.max(0) - 1e-5)
    assert np.all(hi - lo < (world.max(0) - world.min(0)) * 1.3 + 0.05)


@pytest.mark.parametrize("skinning", ["lbs", "dqs"])
def test_gpu_poses_the_figure_like_the_cpu(gl, mocap, skinning):
    prim, skin = bone_figure(mocap.skeleton)
    pose = evaluate(mocap.skeleton, mocap.skins, mocap.clips[0], [7.3])
    view = HeadlessView(mocap, (32, 32), samples=0, ctx=gl)
    try:
        got = view.renderer.capture_positions(pose, RenderOptions(skinning=skinning))
    finally:
        view.release()
    pal = pose.world[0][prim.joints[:, 0]] @ skin.inverse_bind[prim.joints[:, 0]]
    want = np.einsum("vij,vj->vi", pal[:, :3, :3], prim.positions) + pal[:, :3, 3]
    assert len(got) == 1 and np.abs(got[0]).max() > 0
    assert np.abs(got[0] - want).max() < 1e-5 * np.ptp(want, axis=0).max()


def test_figure_draws_with_the_heat_map_of_a_selected_joint(gl, mocap):
    from viewer.render.camera import OrbitCamera

    pose = evaluate(mocap.skeleton, mocap.skins, mocap.clips[0], [1.0])
    view = HeadlessView(mocap, (64, 48), samples=0, ctx=gl)
    try:
        camera = OrbitCamera().frame(pose.world[0, :, :3, 3].min(0), pose.world[0, :, :3, 3].max(0), 64 / 48)
        rgb = view.render(pose, camera, RenderOptions(heat_joint=mocap.skeleton.index("LeftArm")))
    finally:
        view.release()
    assert rgb.std() > 1  # something drawn
