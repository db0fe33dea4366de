"""Crowd placement is seeded and culling keeps exactly the spheres that touch the frustum."""

import numpy as np
import pyrr

from viewer.anim.crowd_layout import CrowdLayout, cull, frustum_planes, sphere, world_centers
from viewer.anim.transform import from_pyrr


def view_proj(eye=(0.0, 0.0, 10.0), target=(0.0, 0.0, 0.0)):
    proj = from_pyrr(pyrr.matrix44.create_perspective_projection(60.0, 1.0, 0.1, 100.0))
    return proj @ from_pyrr(pyrr.matrix44.create_look_at(eye, target, (0.0, 1.0, 0.0)))


def test_layout_is_seeded_and_varied():
    a, b = CrowdLayout.seeded(50, 3, 2.0, seed=7), CrowdLayout.seeded(50, 3, 2.0, seed=7)
    for field in ("positions", "yaw", "clip", "phase", "speed", "shake_amplitude", "shake_phase"):
        assert np.array_equal(getattr(a, field), getattr(b, field))
    assert set(a.clip) == {0, 1, 2} and np.ptp(a.phase) > 1 and np.ptp(a.speed) > 0.1
    c = CrowdLayout.seeded(50, 3, 2.0, seed=8)
    assert not np.array_equal(a.phase, c.phase)
    # grid cells are spacing apart: no two characters closer than the jitter allows
    d = np.linalg.norm(a.positions[:, None] - a.positions[None], axis=-1) + np.eye(50) * 1e9
    assert d.min() > 2.0 * 0.69
    assert np.all(CrowdLayout.seeded(5, 1, 1.0, shake=False).shake_amplitude == 0)


def test_matrices_place_the_sphere_centres():
    lay = CrowdLayout.seeded(20, 1, 3.0, seed=1)
    center = np.array([0.2, 0.9, -0.1])
    m = lay.matrices()
    np.testing.assert_allclose((m @ np.append(center, 1.0))[:, :3], world_centers(lay, center), atol=1e-12)
    np.testing.assert_allclose(m[:, :3, :3] @ m[:, :3, :3].transpose(0, 2, 1), np.tile(np.eye(3), (20, 1, 1)),
                               atol=1e-12)


def test_frustum_planes_point_inwards():
    planes = frustum_planes(view_proj())
    assert np.all(planes @ [0.0, 0.0, 0.0, 1.0] > 0)  # the target is inside every plane
    assert np.any(planes @ [0.0, 0.0, 20.0, 1.0] < 0)  # behind the eye is outside


def test_cull_keeps_what_touches_the_frustum_only():
    vp = view_proj()
    centers = np.array([[0, 0, 0], [0, 0, 20], [30, 0, 0], [6.5, 0, 0], [0, 0, -90.5], [0, 0, -120.0]])
    # far plane at z = -90; x = 6.5 at distance 10 is just outside a 60 degree frustum (half width
    # 5.77): in with r = 1, out with r = 0.1
    assert list(cull(vp, centers, 1.0)) == [0, 3, 4]
    assert list(cull(vp, centers, 0.1)) == [0]
    assert sphere([0, 0, 0], [2, 2, 1])[1] == 1.5
