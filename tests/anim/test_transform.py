import numpy as np
import pyrr

from viewer.anim import quat
from viewer.anim.transform import compose, decompose, from_pyrr, to_pyrr, transform_points


def test_convention_column_vectors_translation_in_last_column():
    m = compose(np.array([1.0, 2.0, 3.0]), quat.IDENTITY, np.ones(3))
    np.testing.assert_array_equal(m[:3, 3], [1, 2, 3])
    np.testing.assert_array_equal(m @ [0, 0, 0, 1], [1, 2, 3, 1])


def test_compose_is_t_r_s_in_that_order():
    t = np.array([1.0, 0, 0])
    r = quat.from_axis_angle([0, 0, 1], np.pi / 2)
    s = np.array([2.0, 1.0, 1.0])
    # scale x by 2 -> (2,0,0); rotate 90 about z -> (0,2,0); translate -> (1,2,0)
    p = transform_points(compose(t, r, s), np.array([1.0, 0, 0]))
    np.testing.assert_allclose(p, [1, 2, 0], atol=1e-12)


def test_decompose_round_trip_including_mirror():
    rng = np.random.default_rng(5)
    t = rng.normal(size=(50, 3))
    r = quat.normalize(rng.normal(size=(50, 4)))
    s = rng.uniform(0.2, 3.0, size=(50, 3))
    s[::3, 0] *= -1
    m = compose(t, r, s)
    np.testing.assert_allclose(compose(*decompose(m)), m, atol=1e-9)


def test_pyrr_boundary_is_a_transpose():
    # pyrr builds row-vector matrices: the translation sits in the last row.
    pm = pyrr.matrix44.create_from_translation([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(pm[3, :3], [1, 2, 3])
    m = from_pyrr(pm)
    np.testing.assert_array_equal(m[:3, 3], [1, 2, 3])
    np.testing.assert_array_equal(to_pyrr(m), pm)
    # a projection: in column-vector form clip w = -z_eye sits in row 3
    proj = from_pyrr(pyrr.matrix44.create_perspective_projection(60.0, 1.5, 0.1, 100.0))
    np.testing.assert_array_equal(proj[3], [0, 0, -1, 0])


def test_pyrr_quaternion_matrices_rotate_the_other_way():
    # Why rotations never cross the pyrr boundary: its quaternion -> matrix is our inverse.
    q = quat.from_axis_angle([0, 0, 1], 0.7)
    pm = from_pyrr(pyrr.matrix44.create_from_quaternion(pyrr.Quaternion(q)))
    np.testing.assert_allclose(pm[:3, :3], quat.to_matrix(quat.conjugate(q)), atol=1e-7)
