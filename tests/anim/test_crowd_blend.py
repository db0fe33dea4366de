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
