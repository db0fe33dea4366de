import numpy as np

from viewer.anim import quat
from viewer.anim.blending import add, mix, override
from viewer.anim.masks import joint_mask
from viewer.anim.sampling import LocalPose
from viewer.anim.skeleton import Skeleton


def skel():
    #  root(0) -> spine(1) -> arm(2)
    #          -> leg(3)
    return Skeleton(names=("root", "spine", "arm", "leg"), parents=np.array([-1, 0, 1, 0]),
                    rest_translation=np.array([[0, 1, 0], [0, 0.5, 0], [0.3, 0, 0], [0.1, -0.5, 0.0]]),
                    rest_rotation=np.tile(quat.IDENTITY, (4, 1)), rest_scale=np.ones((4, 3)))


def pose(angle, t=0.0):
    q = np.tile(quat.from_axis_angle([0, 0, 1], angle), (1, 4, 1))
    return LocalPose(np.full((1, 4, 3), t), q, np.ones((1, 4, 3)))


def angle_of(q):
    return 2 * np.arctan2(q[..., 2], q[..., 3])


def test_mix_of_two_is_the_weighted_rotation():
    out = mix([pose(0.0), pose(1.0)], [0.5, 0.5], skel())
    np.testing.assert_allclose(angle_of(out.rotation), 0.5, atol=1e-12)


def test_quaternion_signs_are_aligned_to_the_first_layer():
    b = pose(1.0)
    b.rotation = -b.rotation  # the same rotation, stored in the other hemisphere
    out = mix([pose(0.0), b], [0.5, 0.5], skel())
    np.testing.assert_allclose(np.abs(angle_of(out.rotation)), 0.5, atol=1e-12)


def test_total_weight_below_one_falls_back_to_the_rest_pose_not_zero():
    sk = skel()
    out = mix([pose(1.0, t=2.0)], [0.25], sk)
    # a quarter of the way from rest to the clip: no collapse to the origin, no T-pose flash
    np.testing.assert_allclose(out.translation[0], 0.75 * sk.rest_translation + 0.25 * 2.0, atol=1e-12)
    # rotations blend as a normalised weighted sum (nlerp), as in ozz
    q = 0.75 * quat.IDENTITY + 0.25 * quat.from_axis_angle([0, 0, 1], 1.0)
    np.testing.assert_allclose(out.rotation[0, 0], q / np.linalg.norm(q), atol=1e-12)
    faded = mix([pose(1.0, t=2.0)], [0.0], sk)
    np.testing.assert_allclose(faded.translation[0], sk.rest_translation, atol=1e-12)


def test_mask_confines_an_override_to_its_subtree():
    sk = skel()
    mask = joint_mask(sk, "spine")
    np.testing.assert_array_equal(mask, [0, 1, 1, 0])
    out = override(pose(0.0), pose(1.0), mask)
    np.testing.assert_allclose(angle_of(out.rotation[0]), [0, 1, 1, 0], atol=1e-12)


def test_mask_weights_and_deeper_roots_override():
    sk = skel()
    np.testing.assert_array_equal(joint_mask(sk, "root:0.2,spine:0.5,arm:1"), [0.2, 0.5, 1, 0.2])


def test_additive_adds_the_difference_from_the_reference():
    base = pose(0.3, t=1.0)
    ref = pose(0.1, t=0.5)
    layer = pose(0.4, t=0.75)
    out = add(base, layer, ref, 1.0)
    np.testing.assert_allclose(angle_of(out.rotation), 0.6, atol=1e-12)
    np.testing.assert_allclose(out.translation, 1.25, atol=1e-12)
    half = add(base, layer, ref, 0.5)
    np.testing.assert_allclose(angle_of(half.rotation), 0.45, atol=1e-12)
    same = add(base, ref, ref, 1.0)  # the layer at its reference frame adds nothing
    np.testing.assert_allclose(same.rotation, base.rotation, atol=1e-12)
