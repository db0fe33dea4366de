import numpy as np
import pytest

from viewer.anim import quat
from viewer.anim.clip import Channel, build_clip
from viewer.anim.sampling import hermite, sample, sample_track
from viewer.anim.skeleton import Skeleton


def one_joint():
    return Skeleton(names=("a",), parents=np.array([-1]), rest_translation=np.zeros((1, 3)),
                    rest_rotation=np.array([[0, 0, 0, 1.0]]), rest_scale=np.ones((1, 3)))


def track_of(path, interp, times, values):
    clip = build_clip("c", [Channel(0, path, interp, np.asarray(times, float), np.asarray(values, float))])
    return clip.tracks[0]


TIMES = [0.0, 1.0, 3.0, 3.5]
VALUES = [[0, 0, 0], [1, 2, 0], [4, 0, 1], [4, 4, 4]]


def at(track, t, mode="auto"):
    return sample_track(track, np.atleast_1d(np.asarray(t, float)), mode)[:, 0]


def test_step_holds_until_the_next_key():
    tr = track_of("translation", "STEP", TIMES, VALUES)
    np.testing.assert_array_equal(at(tr, [0.0, 0.99, 1.0, 2.9, 3.0, 10.0]),
                                  [VALUES[0], VALUES[0], VALUES[1], VALUES[1], VALUES[2], VALUES[3]])


def test_linear_and_clamping_outside_the_keys():
    tr = track_of("translation", "LINEAR", TIMES, VALUES)
    np.testing.assert_allclose(at(tr, 2.0), [[2.5, 1.0, 0.5]], atol=1e-12)
    np.testing.assert_array_equal(at(tr, -5.0), [VALUES[0]])
    np.testing.assert_array_equal(at(tr, 99.0), [VALUES[3]])


def test_nearest_picks_the_closer_key_and_a_tie_takes_the_earlier():
    tr = track_of("translation", "LINEAR", TIMES, VALUES)
    np.testing.assert_array_equal(at(tr, [0.49, 0.5, 0.51, 1.9, 2.1], "nearest"),
                                  [VALUES[0], VALUES[0], VALUES[1], VALUES[1], VALUES[2]])


def test_cubicspline_matches_the_spec_formula():
    # glTF Appendix C: p(t) = (2t^3-3t^2+1)p0 + (t^3-2t^2+t)m0 + (-2t^3+3t^2)p1 + (t^3-t^2)m1,
    # with m0 = (t1 - t0) * out-tangent(k), m1 = (t1 - t0) * in-tangent(k+1).
    times = [0.0, 2.0]
    keys = np.array([[[9, 9, 9], [0, 0, 0], [1, -1, 2]],  # in, value, out
                     [[3, 0, -1], [1, 2, 3], [9, 9, 9]]], float)
    tr = track_of("translation", "CUBICSPLINE", times, keys)
    for t in (0.0, 0.3, 1.0, 1.7, 2.0):
        u, dt = t / 2.0, 2.0
        p0, m0, p1, m1 = keys[0, 1], dt * keys[0, 2], keys[1, 1], dt * keys[1, 0]
        expected = ((2 * u**3 - 3 * u**2 + 1) * p0 + (u**3 - 2 * u**2 + u) * m0
                    + (-2 * u**3 + 3 * u**2) * p1 + (u**3 - u**2) * m1)
        np.testing.assert_allclose(at(tr, t)[0], expected, atol=1e-12)


def test_cubicspline_rotation_is_normalised():
    q0, q1 = quat.from_axis_angle([0, 1, 0], 0.0), quat.from_axis_angle([0, 1, 0], 1.5)
    keys = np.array([[np.zeros(4), q0, np.ones(4)], [np.ones(4), q1, np.zeros(4)]])
    tr = track_of("rotation", "CUBICSPLINE", [0.0, 1.0], keys)
    q = at(tr, np.linspace(0, 1, 7))
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-12)


def test_cubic_mode_passes_through_every_key_and_is_c1():
    tr = track_of("translation", "LINEAR", TIMES, VALUES)
    np.testing.assert_allclose(at(tr, TIMES, "cubic"), VALUES, atol=1e-12)
    h = 1e-6
    for k in (1, 2):  # interior keys: left and right derivatives agree
        t = TIMES[k]
        left = (at(tr, t, "cubic") - at(tr, t - h, "cubic")) / h
        right = (at(tr, t + h, "cubic") - at(tr, t, "cubic")) / h
        np.testing.assert_allclose(left, right, atol=1e-4)


def test_cubic_rotation_is_smooth_unit_and_through_keys():
    angles = [0.0, 0.4, 1.5, 1.7]
    qs = [quat.from_axis_angle([0, 0, 1], a) for a in angles]
    qs[2] = -qs[2]  # a key stored in the other hemisphere must not cause a detour
    tr = track_of("rotation", "LINEAR", TIMES, qs)
    q = at(tr, np.linspace(0, 3.5, 50), "cubic")
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-12)
    through = at(tr, TIMES, "cubic")
    np.testing.assert_allclose(np.abs(np.sum(through * np.array(qs), -1)), 1.0, atol=1e-12)
    ang = 2 * np.arctan2(q[:, 2] * np.sign(q[:, 3]), np.abs(q[:, 3]))
    assert np.all(np.diff(ang) > -1e-9)  # monotone: no flip through the long way


def test_linear_rotation_slerps_on_the_shortest_path():
    q0 = quat.from_axis_angle([0, 1, 0], 0.0)
    q1 = -quat.from_axis_angle([0, 1, 0], 1.0)
    tr = track_of("rotation", "LINEAR", [0.0, 1.0], [q0, q1])
    mid = at(tr, 0.5)[0]
    assert abs(abs(np.dot(mid, quat.from_axis_angle([0, 1, 0], 0.5))) - 1) < 1e-12


def test_rotation_keys_are_normalised_on_load():
    q = quat.from_axis_angle([1, 0, 0], 0.3) * 1.01
    tr = track_of("rotation", "STEP", [0.0], [q])
    np.testing.assert_allclose(np.linalg.norm(at(tr, 0.0)), 1.0, atol=1e-12)


def test_single_key_channel_holds_its_value():
    tr = track_of("translation", "LINEAR", [2.0], [[1, 2, 3]])
    np.testing.assert_array_equal(at(tr, [0.0, 2.0, 5.0]), [[1, 2, 3]] * 3)


def test_sample_batches_times_and_rests_unanimated_joints():
    skel = Skeleton(names=("a", "b"), parents=np.array([-1, 0]),
                    rest_translation=np.array([[0, 0, 0], [0, 1, 0.0]]),
                    rest_rotation=np.tile([0, 0, 0, 1.0], (2, 1)), rest_scale=np.ones((2, 3)))
    clip = build_clip("c", [Channel(0, "translation", "LINEAR", np.array([0.0, 1.0]),
                                    np.array([[0, 0, 0], [2, 0, 0.0]]))])
    pose = sample(clip, skel, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(pose.translation[:, 0, 0], [0, 1, 2])
    np.testing.assert_array_equal(pose.translation[:, 1], [[0, 1, 0]] * 3)
    assert clip.duration == 1.0


def test_many_channels_of_different_lengths_in_one_track():
    rng = np.random.default_rng(0)
    channels, expected = [], []
    for c in range(20):
        k = int(rng.integers(1, 9))
        times = np.cumsum(rng.uniform(0.1, 1.0, k))
        vals = rng.normal(size=(k, 3))
        channels.append(Channel(c, "translation", "LINEAR", times, vals))
        expected.append((times, vals))
    skel = Skeleton(names=tuple(map(str, range(20))), parents=np.full(20, -1),
                    rest_translation=np.zeros((20, 3)), rest_rotation=np.tile([0, 0, 0, 1.0], (20, 1)),
                    rest_scale=np.ones((20, 3)))
    ts = np.linspace(-0.5, 8, 40)
    pose = sample(build_clip("c", channels), skel, ts)
    for c, (times, vals) in enumerate(expected):
        for d in range(3):
            np.testing.assert_allclose(pose.translation[:, c, d], np.interp(ts, times, vals[:, d]),
                                       atol=1e-12)


def test_hermite_endpoints():
    p0, p1 = np.array([[[0.0, 1]]]), np.array([[[2.0, 3]]])
    m = np.zeros_like(p0)
    np.testing.assert_array_equal(hermite(p0, m, p1, m, np.array([[0.0]])), p0)
    np.testing.assert_array_equal(hermite(p0, m, p1, m, np.array([[1.0]])), p1)


def test_unknown_mode_is_refused():
    with pytest.raises(ValueError, match="interpolation mode"):
        sample(None, one_joint(), 0.0, mode="bicubic")
