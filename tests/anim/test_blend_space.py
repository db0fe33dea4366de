"""Blend-space weights, checked by number: inside triangles, on edges, outside the hull, snap, wrap, smoothing."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from viewer.anim.blend_space import (
    Axis,
    BlendSpace1D,
    BlendSpace2D,
    DirectionalBlendSpace,
    Sample,
    Smoother,
    delaunay,
    hull_edges,
)


def space1d(xs, **axis):
    return BlendSpace1D([Sample(f"c{k}", (x,)) for k, x in enumerate(xs)], Axis(**axis) if axis else None)


def test_1d_linear_between_neighbours_in_declaration_order():
    s = space1d([4.0, 0.0, 1.5])  # declared unsorted: weights come back in this order
    np.testing.assert_allclose(s.weights(0.75), [0.0, 0.5, 0.5])
    np.testing.assert_allclose(s.weights(2.75), [0.5, 0.0, 0.5])
    np.testing.assert_array_equal(s.weights(1.5), [0.0, 0.0, 1.0])  # exactly the sample


def test_1d_held_at_the_ends_and_by_the_axis_range():
    s = space1d([0.0, 1.0, 2.0], min=-1.0, max=3.0)
    np.testing.assert_array_equal(s.weights(-0.5), [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(s.weights(99.0), [0.0, 0.0, 1.0])


def test_1d_snap_rounds_the_input_to_the_grid_from_min():
    s = space1d([0.0, 1.0], min=0.0, max=1.0, snap=0.25)
    np.testing.assert_allclose(s.weights(0.3), [0.75, 0.25])  # 0.3 -> 0.25
    np.testing.assert_allclose(s.weights(0.4), [0.5, 0.5])  # 0.4 -> 0.5


def test_1d_wrap_blends_across_the_ends():
    # directions: -180 and 180 are one place; samples at -90, 0, 90: between 90 and -90 + 360 across 180
    s = space1d([-90.0, 0.0, 90.0], min=-180.0, max=180.0, wrap=True)
    np.testing.assert_allclose(s.weights(180.0), [0.5, 0.0, 0.5])
    np.testing.assert_allclose(s.weights(135.0), [0.25, 0.0, 0.75])
    np.testing.assert_allclose(s.weights(-135.0), [0.75, 0.0, 0.25])
    np.testing.assert_allclose(s.weights(450.0), [0.0, 0.0, 1.0])  # 450 wraps to 90


def square_with_centre():
    pts = [(0, 0), (4, 0), (0, 2), (4, 2), (2, 1)]
    return BlendSpace2D([Sample(k, p) for k, p in enumerate(pts)], (Axis(0, 4), Axis(0, 2)))


def test_2d_barycentric_inside_a_triangle():
    s = square_with_centre()
    # (1, 0.25) normalised (0.25, 0.125) lies in triangle (0,0)-(4,0)-(2,1): w = (0.625, 0.125, 0.25)
    np.testing.assert_allclose(s.weights(1.0, 0.25), [0.625, 0.125, 0, 0, 0.25], atol=1e-12)
    w = s.weights(1.0, 0.25)
    pts = s.points
    np.testing.assert_allclose(w @ pts, [1.0, 0.25], atol=1e-12)  # the weights reproduce the point


def test_2d_on_an_edge_two_weights():
    s = square_with_centre()
    np.testing.assert_allclose(s.weights(1.0, 0.5), [0.5, 0, 0, 0, 0.5], atol=1e-12)  # the diagonal
    np.testing.assert_allclose(s.weights(3.0, 0.0), [0.25, 0.75, 0, 0, 0], atol=1e-12)  # the hull
    np.testing.assert_array_equal(s.weights(2.0, 1.0), [0, 0, 0, 0, 1.0])


def test_2d_outside_the_hull_the_nearest_edge_point():
    s = BlendSpace2D([Sample(k, p) for k, p in enumerate([(0, 0), (1, 0), (0, 1)])],
                     (Axis(-2, 2), Axis(-2, 2)))
    # below the bottom edge: projected straight up onto it
    np.testing.assert_allclose(s.weights(0.25, -1.0), [0.75, 0.25, 0.0], atol=1e-12)
    # beyond the hypotenuse: its nearest point (0.5, 0.5)
    np.testing.assert_allclose(s.weights(2.0, 2.0), [0.0, 0.5, 0.5], atol=1e-12)
    # past a corner: that corner alone
    np.testing.assert_allclose(s.weights(-1.0, -1.0), [1.0, 0.0, 0.0], atol=1e-12)
    assert s.containing(2.0, 2.0) is None and s.containing(0.2, 0.2) == 0


def test_2d_snap_and_wrap_per_axis():
    s = BlendSpace2D([Sample(k, p) for k, p in enumerate([(-90, 0), (90, 0), (-90, 1), (90, 1)])],
                     (Axis(-180, 180, wrap=True), Axis(0, 1, snap=0.5)))
    a = s.weights(0.0, 0.3)  # y snaps to 0.5
    np.testing.assert_allclose(a @ s.points, [0.0, 0.5], atol=1e-12)
    b = s.weights(360.0, 0.3)  # x wraps 360 -> 0: the same weights
    np.testing.assert_allclose(a, b, atol=1e-12)


def test_2d_collinear_samples_fall_back_to_segments():
    s = BlendSpace2D([Sample(k, p) for k, p in enumerate([(0, 0), (2, 2), (1, 1)])], (Axis(0, 2), Axis(0, 2)))
    assert len(s.triangles) == 0
    np.testing.assert_allclose(s.weights(0.5, 0.5), [0.5, 0.0, 0.5], atol=1e-12)


def test_delaunay_empty_circumcircles_and_euler_count():
    rng = np.random.default_rng(3)
    pts = rng.random((40, 2))
    tris = delaunay(pts)
    hull = hull_edges(tris)
    assert len(tris) == 2 * len(pts) - 2 - len(hull)  # every point used, a triangulation of the hull
    for t in tris:
        a, b, c = pts[t]  # counter-clockwise
        for p in pts:
            rows = [(q - p).tolist() + [float((q - p) @ (q - p))] for q in (a, b, c)]
            assert np.linalg.det(np.array(rows)) <= 1e-12  # no point strictly inside a circumcircle


def test_weights_sum_to_one_and_reproduce_points_inside():
    s = square_with_centre()
    for x, y in itertools.product(np.linspace(0, 4, 9), np.linspace(0, 2, 5)):
        w = s.weights(x, y)
        assert w.min() >= 0 and abs(w.sum() - 1) < 1e-12
        np.testing.assert_allclose(w @ s.points, [x, y], atol=1e-9)


def test_two_samples_at_one_point_are_refused():
    with pytest.raises(ValueError, match="same point"):
        space1d([1.0, 1.0])


def test_smoothing_is_exponential_and_step_independent():
    ax = Axis(0, 10, smoothing=0.5)
    a, b = Smoother(ax, 0.0), Smoother(ax, 0.0)
    a.step(10.0, 1.0)
    for _ in range(60):
        b.step(10.0, 1.0 / 60)
    assert a.value == pytest.approx(10.0 * (1 - np.exp(-2.0)), rel=1e-12)
    assert b.value == pytest.approx(a.value, rel=1e-12)


def test_smoothing_on_a_wrapped_axis_goes_the_short_way():
    s = Smoother(Axis(-180, 180, wrap=True, smoothing=1.0), 170.0)
    s.step(-170.0, 1e9)  # all the way: 20 degrees on through 180, not 340 back
    assert s.value == pytest.approx(-170.0)
    s = Smoother(Axis(-180, 180, wrap=True, smoothing=1.0), 170.0)
    s.step(-170.0, 1.0)
    assert s.value > 170.0 or s.value < -170.0


def directional():
    pts = [(0, 0), (1, 0), (0, 1), (-1, 0), (0, -1), (2, 0)]  # still, walk 4 ways, run forward
    return DirectionalBlendSpace([Sample(k, p) for k, p in enumerate(pts)], (Axis(-3, 3), Axis(-3, 3)))


def test_directional_splits_by_angle_at_one_speed_and_by_speed_on_one_line():
    s = directional()
    np.testing.assert_allclose(s.weights(np.cos(np.pi / 4), np.sin(np.pi / 4)), [0, 0.5, 0.5, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(s.weights(0.5, 0.0), [0.5, 0.5, 0, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(s.weights(1.5, 0.0), [0, 0.5, 0, 0, 0, 0.5], atol=1e-12)
    for k, p in enumerate(s.points):
        w = s.weights(*p)
        assert w[k] == 1.0 and w.sum() == 1.0  # each sample exactly at its own point
    np.testing.assert_array_equal(s.weights(3.0, 0.0), [0, 0, 0, 0, 0, 1.0])  # past the fastest: it alone


def test_directional_weights_are_a_partition_everywhere():
    s = directional()
    for x, y in itertools.product(np.linspace(-2.5, 2.5, 11), repeat=2):
        w = s.weights(x, y)
        assert w.min() >= 0 and abs(w.sum() - 1) < 1e-12
