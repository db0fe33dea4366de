import numpy as np

from viewer.anim import quat
from viewer.anim.skinning import cpu_skin, limit_influences, palette
from viewer.anim.transform import compose


def test_palette_is_world_times_inverse_bind():
    world = compose(np.array([[1.0, 0, 0], [0, 2, 0]]), np.tile(quat.IDENTITY, (2, 1)), np.ones((2, 3)))
    ibm = np.linalg.inv(compose(np.array([[0.5, 0, 0], [0, 1, 0]]), np.tile(quat.IDENTITY, (2, 1)),
                                np.ones((2, 3))))
    pal = palette(world, np.array([1, 0]), ibm[[1, 0]])
    assert pal.dtype == np.float32 and pal.flags.c_contiguous
    np.testing.assert_allclose(pal[0][:3, 3], [0, 1, 0])
    np.testing.assert_allclose(pal[1][:3, 3], [0.5, 0, 0])


def test_cpu_skin_blends_two_bones():
    # vertex at x=1, half on a bone that stays, half on one that moves up by 2: ends up 1 higher
    pal = np.stack([np.eye(4), compose(np.array([0, 2.0, 0]), quat.IDENTITY, np.ones(3))])
    p, n = cpu_skin(np.array([[1.0, 0, 0]]), np.array([[0, 1, 0, 0]]), np.array([[0.5, 0.5, 0, 0]]),
                    pal, normals=np.array([[0, 0, 1.0]]))
    np.testing.assert_allclose(p, [[1, 1, 0]], atol=1e-12)
    np.testing.assert_allclose(n, [[0, 0, 1]], atol=1e-12)


def test_normals_use_the_inverse_transpose_under_non_uniform_scale():
    pal = compose(np.zeros(3), quat.IDENTITY, np.array([4.0, 1.0, 1.0]))[None]
    n0 = np.array([[1.0, 1.0, 0]]) / np.sqrt(2)
    _, n = cpu_skin(np.zeros((1, 3)), np.zeros((1, 4), int), np.array([[1.0, 0, 0, 0]]), pal, n0)
    expected = np.array([0.25, 1.0, 0]) / np.linalg.norm([0.25, 1.0, 0])
    np.testing.assert_allclose(n[0], expected, atol=1e-12)


def test_limit_influences_keeps_the_largest_renormalised():
    j, w = limit_influences(np.array([[3, 1, 2, 0]]), np.array([[0.1, 0.5, 0.3, 0.1]]), 2)
    np.testing.assert_array_equal(j[0, :2], [1, 2])
    np.testing.assert_allclose(w[0], [0.625, 0.375, 0, 0])
