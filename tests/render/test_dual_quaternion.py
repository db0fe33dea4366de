"""Dual-quaternion skinning keeps the volume of a joint twisted by 180 degrees; LBS collapses."""

import numpy as np

from tests.render.models import twisted_pair
from viewer.anim.pose import evaluate
from viewer.io import load
from viewer.render.headless import HeadlessView
from viewer.render.renderer import RenderOptions


def middle_ring_radius(gl, path, skinning):
    model = load(path)
    pose = evaluate(model.skeleton, model.skins, model.clips[0], [1.0])
    view = HeadlessView(model, (32, 32), samples=0, ctx=gl)
    got = view.renderer.capture_positions(pose, RenderOptions(skinning=skinning))[0]
    view.release()
    bind = model.meshes[0].primitives[0].positions
    ring = np.abs(bind[:, 1] - 1.0) < 1e-4
    ring &= np.linalg.norm(bind[:, [0, 2]], axis=1) > 0.1  # the tube wall, not the caps
    assert ring.sum() == 24
    return np.linalg.norm(got[ring][:, [0, 2]], axis=1)


def test_lbs_collapses_and_dqs_keeps_the_radius(gl, tmp_path):
    path = tmp_path / "twist.glb"
    twisted_pair(path)
    lbs = middle_ring_radius(gl, path, "lbs")
    dqs = middle_ring_radius(gl, path, "dqs")
    assert lbs.max() < 1e-5  # candy wrapper: the ring shrinks to the axis
    np.testing.assert_allclose(dqs, 0.2, rtol=1e-4)
