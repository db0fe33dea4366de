import numpy as np

from viewer.anim import quat
from viewer.anim.hierarchy import local_matrices, local_to_world
from viewer.anim.skeleton import Skeleton


def chain():
    #   root (0) at origin, rotated 90 deg about z
    #    +-- mid (1), 1 m along local x
    #         +-- tip (2), 1 m along local x
    #    +-- side (3), 2 m along local y
    t = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0], [0, 2, 0]], float)
    r = np.tile(quat.IDENTITY, (4, 1))
    r[0] = quat.from_axis_angle([0, 0, 1], np.pi / 2)
    return Skeleton(names=("root", "mid", "tip", "side"), parents=np.array([-1, 0, 1, 0]),
                    rest_translation=t, rest_rotation=r, rest_scale=np.ones((4, 3)))


def test_world_positions_of_a_hand_built_chain():
    sk = chain()
    local = local_matrices(sk, sk.rest_translation, sk.rest_rotation, sk.rest_scale)
    world = local_to_world(sk, local)
    np.testing.assert_allclose(world[:, :3, 3], [[0, 0, 0], [0, 1, 0], [0, 2, 0], [-2, 0, 0]],
                               atol=1e-12)


def test_batched_equals_one_at_a_time():
    sk = chain()
    rng = np.random.default_rng(0)
    r = quat.normalize(rng.normal(size=(5, 4, 4)))
    t = rng.normal(size=(5, 4, 3))
    local = local_matrices(sk, t, r, np.ones((5, 4, 3)))
    world = local_to_world(sk, local)
    for n in range(5):
        w = [None] * 4
        for j in range(4):
            p = sk.parents[j]
            w[j] = local[n, j] if p < 0 else w[p] @ local[n, j]
        np.testing.assert_allclose(world[n], np.stack(w), atol=1e-12)


def test_skeleton_refuses_non_topological_order():
    import pytest

    with pytest.raises(ValueError, match="topological"):
        Skeleton(names=("a", "b"), parents=np.array([1, -1]), rest_translation=np.zeros((2, 3)),
                 rest_rotation=np.tile(quat.IDENTITY, (2, 1)), rest_scale=np.ones((2, 3)))


def test_subtree_mask():
    np.testing.assert_array_equal(chain().subtree_mask(1), [False, True, True, False])
