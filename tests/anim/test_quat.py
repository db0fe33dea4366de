import numpy as np

from viewer.anim import quat


def test_to_matrix_matches_axis_angle_rotation():
    q = quat.from_axis_angle([0, 0, 1], np.pi / 2)
    m = quat.to_matrix(q)
    np.testing.assert_allclose(m @ [1, 0, 0], [0, 1, 0], atol=1e-12)


def test_from_matrix_round_trip_all_branches():
    rng = np.random.default_rng(3)
    q = quat.normalize(rng.normal(size=(500, 4)))
    # include rotations near 180 degrees about each axis (the w ~ 0 branches)
    q = np.concatenate([q, [[1, 0, 0, 1e-9], [0, 1, 0, 0], [0, 0, 1, 0]]])
    q = quat.normalize(q)
    back = quat.from_matrix(quat.to_matrix(q))
    dots = np.abs(np.sum(back * q, axis=-1))
    np.testing.assert_allclose(dots, 1.0, atol=1e-9)


def test_slerp_takes_the_shortest_path():
    a = quat.from_axis_angle([0, 1, 0], 0.0)
    b = -quat.from_axis_angle([0, 1, 0], 0.5)  # same rotation, opposite hemisphere
    mid = quat.slerp(a, b, 0.5)
    expected = quat.from_axis_angle([0, 1, 0], 0.25)
    assert abs(abs(np.dot(mid, expected)) - 1.0) < 1e-12


def test_slerp_constant_angular_speed():
    a = quat.from_axis_angle([1, 0, 0], 0.0)
    b = quat.from_axis_angle([1, 0, 0], 2.0)
    u = np.linspace(0, 1, 11)
    q = quat.slerp(np.broadcast_to(a, (11, 4)), np.broadcast_to(b, (11, 4)), u)
    angles = 2 * np.arctan2(np.linalg.norm(q[:, :3], axis=1), q[:, 3])
    np.testing.assert_allclose(angles, 2.0 * u, atol=1e-12)


def test_slerp_nearly_equal_is_stable():
    a = quat.from_axis_angle([0, 0, 1], 0.3)
    b = quat.from_axis_angle([0, 0, 1], 0.3 + 1e-9)
    q = quat.slerp(a, b, 0.5)
    assert np.all(np.isfinite(q))
    np.testing.assert_allclose(np.linalg.norm(q), 1.0, atol=1e-12)


def test_multiply_composes_like_matrices():
    rng = np.random.default_rng(1)
    a, b = quat.normalize(rng.normal(size=(2, 4)))
    np.testing.assert_allclose(quat.to_matrix(quat.multiply(a, b)),
                               quat.to_matrix(a) @ quat.to_matrix(b), atol=1e-12)


def test_rotate_matches_matrix():
    rng = np.random.default_rng(2)
    q = quat.normalize(rng.normal(size=(10, 4)))
    v = rng.normal(size=(10, 3))
    np.testing.assert_allclose(quat.rotate(q, v), np.einsum("nij,nj->ni", quat.to_matrix(q), v),
                               atol=1e-12)


def test_normalize_zero_is_identity():
    np.testing.assert_array_equal(quat.normalize(np.zeros(4)), [0, 0, 0, 1])
