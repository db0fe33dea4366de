"""A crowd's blend spaces in closed form equal one SyncGroup stepped per character."""

from __future__ import annotations

import numpy as np
import pytest

from viewer.anim.blend_space import Axis, BlendSpace1D, BlendSpace2D, Sample
from viewer.anim.crowd_blend import CrowdBlend
from viewer.anim.sync import SyncGroup, Track

TRACKS = [Track(0.0, 2.5), Track(0.0, 0.97, markers=((0.42, "left"), (0.95, "right"))),
          Track(0.1, 0.8, rate=1.2, markers=((0.35, "left"), (0.78, "right")))]


@pytest.mark.parametrize("sync", ["none", "phase", "markers"])
def test_closed_form_equals_stepping_each_character(sync):
    space = BlendSpace1D([Sample(k, (x,)) for k, x in enumerate([0.0, 1.0, 3.0])], Axis(0, 3))
    crowd = CrowdBlend(space, TRACKS, sync)
    inputs = np.array([[0.0], [0.4], [1.0], [1.7], [2.2], [3.0]])
    w = crowd.weights(inputs)
    assert w.shape == (6, 3) and np.allclose(w.sum(axis=1), 1.0)
    clock = np.array([0.0, 0.3, 1.1, 2.05, 3.3, 0.77])
    got = crowd.times(clock, w)
    for i in range(len(inputs)):
        g = SyncGroup(TRACKS, sync)
        steps = 200
        for _ in range(steps):
            g.advance(w[i], clock[i] / steps)
        np.testing.assert_allclose(got[i], g.times(w[i]), atol=1e-9)


def test_each_character_its_own_input_in_2d():
    pts = [(0, 0), (1, 0), (0, 1)]
    space = BlendSpace2D([Sample(k, p) for k, p in enumerate(pts)], (Axis(0, 1), Axis(0, 1)))
    crowd = CrowdBlend(space, TRACKS, "phase")
    w = crowd.weights(np.array([[0.2, 0.3], [1.0, 0.0]]))
    np.testing.assert_allclose(w, [[0.5, 0.2, 0.3], [0.0, 1.0, 0.0]], atol=1e-12)
    t = crowd.times(np.array([0.5, 0.5]), w)
    assert t[1, 1] == pytest.approx(0.5)  # alone at its point: its own clock


@pytest.mark.parametrize("backend, tol", [("numpy", 1e-6), ("numba", 1e-5)])  # float32 palettes
@pytest.mark.parametrize("space, sync", [("idle@0,walk@1.5,run@4", "markers"), ("walk@0:0,run@1:0,idle@0:1", "phase")])
def test_each_character_poses_as_one_engine_with_its_input(backend, tol, space, sync):
    """The crowd's character i (its input, its clock) equals the single-character engine's graph."""
    if backend == "numba":
        pytest.importorskip("numba")
    from types import SimpleNamespace

    from tests.conftest import shared_model
    from viewer.anim.crowd_layout import CrowdLayout
    from viewer.anim.crowd_scene import CrowdShake
    from viewer.cli import crowd_blend
    from viewer.io import load
    from viewer.options import defaults, engine_for

    model = load(shared_model("gltf/threejs/Xbot.glb"))
    args = SimpleNamespace(blend_space=space, sync=sync, param=None, seed=3, backend=backend, threads=1,
                           interp="auto")
    layout = CrowdLayout.seeded(5, 1, 2.0, seed=3)
    shake = CrowdShake(np.zeros(model.skeleton.joint_count), (0, 0, 0), (0, 0, 0), 0.0, 0.0)
    anim = crowd_blend.animation(args, model, layout, shake, 1.0)
    index = np.arange(5)
    now = 1.3
    palettes = anim.palettes(now, index)
    clocks = anim.clocks(now, index)
    bind = np.linalg.inv(model.skins[0].inverse_bind)
    for i in index:
        a = defaults()
        a.blend_space, a.sync, a.loop = space, sync, "loop"
        a.param = ":".join(repr(float(v)) for v in anim.inputs[i])
        one = engine_for(model, a, default_mode="loop").pose_at(float(clocks[i]))
        want = layout.matrices(np.array([i]))[0] @ one.palettes[0][0]
        scale = float(np.abs(want[..., :3, 3]).max())
        assert np.abs(palettes[i].astype(np.float64) @ bind - want @ bind).max() <= tol * max(scale, 1.0), i
