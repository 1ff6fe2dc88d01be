"""Smoothing: the faithful global Bezier (Appendix A) and epso-safe's free G1 corner rounding."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from epso import metrics
from epso.maps.occupancy import build_grid
from epso.planners.pso.smoothing import bernstein_basis, corner_curve, global_bezier, round_corners, shortcut
from epso.scenario import scenario_from_dict

coord = st.floats(-100, 100, allow_nan=False, allow_infinity=False)
waypoint_lists = st.lists(st.tuples(coord, coord), min_size=2, max_size=30).map(lambda p: np.array(p, dtype=float))


@settings(max_examples=200, deadline=None)
@given(waypoint_lists, st.integers(2, 300))
def test_bezier_endpoints_are_first_and_last_waypoint(waypoints, n):
    curve = global_bezier(waypoints, n)
    assert curve.shape == (n, 2)
    np.testing.assert_allclose(curve[0], waypoints[0], atol=1e-9)
    np.testing.assert_allclose(curve[-1], waypoints[-1], atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 31), st.lists(st.floats(0, 1), min_size=1, max_size=50))
def test_bernstein_basis_is_a_partition_of_unity(n, ts):
    basis = bernstein_basis(n, np.array(ts))
    assert basis.shape == (n, len(ts))
    assert np.all(basis >= -1e-15)
    np.testing.assert_allclose(basis.sum(axis=0), 1.0, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(waypoint_lists)
def test_bezier_stays_in_the_waypoints_bounding_box(waypoints):
    curve = global_bezier(waypoints, 100)
    assert np.all(curve >= waypoints.min(axis=0) - 1e-6)
    assert np.all(curve <= waypoints.max(axis=0) + 1e-6)


def test_bezier_matches_the_appendix_formula_for_a_cubic():
    """With four waypoints the global curve is the cubic of eq. 3.12-3.13."""
    w = np.array([[0, 0], [1, 3], [4, 3], [5, 0]], dtype=float)
    u = np.linspace(0, 1, 11)
    x = w[0, 0] * (1 - u) ** 3 + 3 * w[1, 0] * u * (1 - u) ** 2 + 3 * w[2, 0] * u**2 * (1 - u) + w[3, 0] * u**3
    y = w[0, 1] * (1 - u) ** 3 + 3 * w[1, 1] * u * (1 - u) ** 2 + 3 * w[2, 1] * u**2 * (1 - u) + w[3, 1] * u**3
    np.testing.assert_allclose(global_bezier(w, 11), np.stack([x, y], axis=1), atol=1e-12)


def test_bezier_cuts_corners_and_that_is_kept():
    """Faithful smoothing: a right-angle waypoint path is cut inside the corner (no 'fix')."""
    w = np.array([[0, 0], [10, 0], [10, 10]], dtype=float)
    curve = global_bezier(w, 100)
    assert np.linalg.norm(curve - [10, 0], axis=1).min() == pytest.approx(np.hypot(2.5, 2.5), abs=0.01)
    assert metrics.turn_points(w) == 1
    assert metrics.turn_points(curve) == 0  # 90 degrees spread over 100 samples


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.floats(1.0, 10.0), st.floats(-140.0, 140.0)), min_size=2, max_size=12),
    st.tuples(st.floats(0, 50), st.floats(0, 50)),
)
def test_round_corners_keeps_ends_and_is_g1(legs, origin):
    heading, pts = 0.0, [np.array(origin, dtype=float)]
    for length, turn in legs:  # a walk: leg lengths 1-10 m, turns up to 140 degrees
        heading += math.radians(turn)
        pts.append(pts[-1] + length * np.array([math.cos(heading), math.sin(heading)]))
    w = np.array(pts)
    smooth = round_corners(w, lambda c: True, max_cut=3.0, step=0.01)
    np.testing.assert_allclose(smooth[0], w[0], atol=1e-9)
    np.testing.assert_allclose(smooth[-1], w[-1], atol=1e-9)
    # G1: sampled at 1 cm, no sample turns by more than a few degrees (no corner is left).
    assert np.degrees(metrics.turning_angles(smooth)).max() < 5.0
    assert metrics.path_length(smooth) <= metrics.path_length(w) + 1e-6


def test_corner_curve_is_tangent_to_both_segments():
    prev, corner, nxt = np.array([0.0, 0.0]), np.array([5.0, 0.0]), np.array([5.0, 5.0])
    c = corner_curve(prev, corner, nxt, cut=2.0, step=0.01)
    np.testing.assert_allclose(c[0], [3, 0])
    np.testing.assert_allclose(c[-1], [5, 2])
    start_dir = (c[1] - c[0]) / np.linalg.norm(c[1] - c[0])
    end_dir = (c[-1] - c[-2]) / np.linalg.norm(c[-1] - c[-2])
    assert start_dir == pytest.approx([1, 0], abs=1e-2)
    assert end_dir == pytest.approx([0, 1], abs=1e-2)


def _corner_scene():
    """An L-shaped corridor: the robot must turn around a box's corner at (10, 10)."""
    return scenario_from_dict(
        {
            "name": "corner",
            "world": {"width": 20, "height": 20, "walls": False},
            "obstacles": [{"kind": "box", "min": [0, 0], "max": [10, 10]}],
            "robots": [{"name": "r", "start": [2, 11.5], "goal": [11.5, 2]}],
        }
    )


def test_round_corners_stays_free_where_the_polyline_hugs_an_obstacle():
    """A polyline touching the corner's inflated zone keeps the sharp corner; a roomy corner is rounded."""
    s = _corner_scene()
    grid = build_grid(s, 0.1)
    radius = 0.5
    tight = np.array([[2, 11.0], [11.0, 11.0], [11.0, 2]])  # 1 m from the box: the corner cannot be cut
    roomy = np.array([[2, 14.0], [14.0, 14.0], [14.0, 2]])

    def free(c):
        return grid.path_free(c, radius)

    assert free(tight) and free(roomy)
    for poly in (tight, roomy):
        smooth = round_corners(poly, free, max_cut=3.0, step=0.25)
        assert metrics.collision_free(smooth, s, radius)
    assert metrics.turn_points(round_corners(roomy, free, 3.0, step=0.25), 5.0) < 20
    tight_smooth = round_corners(tight, free, max_cut=3.0, step=0.25)
    assert np.linalg.norm(tight_smooth - [11.0, 11.0], axis=1).min() < 0.8


def test_shortcut_prunes_by_line_of_sight_and_never_adds_length():
    s = _corner_scene()
    grid = build_grid(s, 0.1)
    zigzag = np.array([[2, 12], [5, 13], [8, 12], [12, 13], [12.5, 9], [12, 5], [11.8, 2]], dtype=float)
    assert grid.path_free(zigzag, 0.5)
    pruned = shortcut(zigzag, lambda a, b: grid.segment_free(a, b, 0.5))
    assert len(pruned) < len(zigzag)
    assert metrics.path_length(pruned) <= metrics.path_length(zigzag)
    assert grid.path_free(pruned, 0.5)
    np.testing.assert_allclose(pruned[[0, -1]], zigzag[[0, -1]])
