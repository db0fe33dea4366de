"""Two-bone IK, soft reach, contacts, lock tracks and look-at, against the geometry they promise."""

from __future__ import annotations

import numpy as np

from viewer.anim import quat
from viewer.anim.ik import between, foot_contacts, lock_track, soft_reach, two_bone


def test_between_turns_u_onto_v():
    rng = np.random.default_rng(0)
    u, v = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    got = quat.rotate(between(u, v), u / np.linalg.norm(u, axis=1, keepdims=True))
    assert np.allclose(got, v / np.linalg.norm(v, axis=1, keepdims=True), atol=1e-9)
    assert np.allclose(quat.rotate(between(u, -u), u), -u, atol=1e-9)


def test_two_bone_reaches_keeps_lengths_and_bends_towards_the_pole():
    rng = np.random.default_rng(1)
    n = 64
    a = rng.normal(size=(n, 3))
    b = a + np.array([0.0, -1.0, 0.0])
    c = b + np.array([0.0, -1.0, 0.0])
    target = a + rng.normal(size=(n, 3)) * 0.6
    pole = a + np.array([0.0, -1.0, 1.0])
    knee, end, r_a, r_b = two_bone(a, b, c, target, pole, soft=0.0)
    assert np.allclose(end, target, atol=1e-9)
    assert np.allclose(np.linalg.norm(knee - a, axis=1), 1.0) and np.allclose(np.linalg.norm(end - knee, axis=1), 1.0)
    # the rotations reproduce those positions
    assert np.allclose(a + quat.rotate(r_a, b - a), knee, atol=1e-9)
    c1 = knee + quat.rotate(r_a, c - b)
    assert np.allclose(knee + quat.rotate(r_b, c1 - knee), end, atol=1e-9)
    # the knee lies on the pole's side of the a-target line
    axis = (target - a) / np.linalg.norm(target - a, axis=1, keepdims=True)
    side = np.sum((knee - a) * np.cross(axis, np.cross(pole - a, axis)), axis=1)
    assert np.all(side >= -1e-9)


def test_soft_reach_never_straightens_and_is_continuous():
    d = np.linspace(0.0, 3.0, 3001)
    r = soft_reach(d, np.full_like(d, 2.0), 0.05)
    assert np.all(r < 2.0) and np.all(np.diff(r) >= 0) and np.allclose(r[d <= 1.9], d[d <= 1.9])
    assert np.abs(np.diff(r)).max() <= 1e-3 + 1e-12


def test_contacts_locks_and_fades():
    times = np.arange(0, 2.0, 1 / 60)
    ankle = np.zeros((len(times), 3))
    ankle[:, 0] = np.where(times < 1.0, 0.001 * times, 1.0 * (times - 1.0))  # planted, then walking off
    ankle[:, 1] = np.where(times < 1.0, 0.0, 0.3)
    contact = foot_contacts(ankle, times, leg_length=1.0)
    assert contact[times < 0.95].all() and not contact[times > 1.05].any()
    target, weight = lock_track(ankle, times, contact, fade=0.1)
    assert np.allclose(target[times < 0.9], ankle[times < 1.0][:, :].mean(axis=0))
    assert np.all(weight[times < 0.99] == 1.0) and np.all(weight[times > 1.2] == 0.0)


def test_solve_limbs_reaches_targets_for_a_batch_of_two_legs():
    from viewer.anim.hierarchy import local_matrices, local_to_world
    from viewer.anim.ik import Limbs, pole_points, solve_limbs
    from viewer.anim.skeleton import Skeleton

    # root, then two legs of (hip, knee, ankle), each bone 0.5 long, straight down with a slight bend
    parents = np.array([-1, 0, 1, 2, 0, 4, 5])
    t = np.array([[0, 1, 0], [0.1, 0, 0], [0, -0.5, 0.02], [0, -0.5, -0.02],
                  [-0.1, 0, 0], [0, -0.5, 0.02], [0, -0.5, -0.02]], float)
    skel = Skeleton(tuple("abcdefg"), parents, t, np.tile([0, 0, 0, 1.0], (7, 1)), np.ones((7, 3)))
    n = 5
    rng = np.random.default_rng(3)
    rot = quat.normalize(np.tile([0, 0, 0, 1.0], (n, 7, 1)) + 0.1 * rng.normal(size=(n, 7, 4)))
    tr, sc = np.repeat(t[None], n, 0), np.ones((n, 7, 3))
    world = local_to_world(skel, local_matrices(skel, tr, rot, sc))
    limbs = Limbs(np.array([1, 4]), np.array([2, 5]), np.array([3, 6]))
    hip, ankle = world[:, [1, 4]][..., :3, 3], world[:, [3, 6]][..., :3, 3]
    target = hip + 0.85 * (ankle - hip) + rng.normal(size=(n, 2, 3)) * 0.05  # within reach
    ankle_q = quat.from_matrix(world[:, [3, 6]][..., :3, :3])
    solve_limbs(world, skel.parents, limbs, target, pole_points(world, limbs, np.array([0, 0, 1.0])),
                np.ones((n, 2)), rot, soft=0.0)
    after = local_to_world(skel, local_matrices(skel, tr, rot, sc))
    assert np.allclose(after[:, [3, 6]][..., :3, 3], target, atol=1e-7)
    assert np.allclose(np.abs(np.sum(quat.from_matrix(after[:, [3, 6]][..., :3, :3]) * ankle_q, -1)), 1.0, atol=1e-7)
