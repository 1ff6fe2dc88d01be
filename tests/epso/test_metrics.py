"""Path metrics: known values on hand-made paths, the thesis' turn rule, and invariances."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from epso import metrics
from epso.geometry import densify
from epso.scenario import scenario_from_dict

SQUARE_WALK = np.array([[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]], dtype=float)


def test_length_and_turns_of_a_rectangle_walk():
    assert metrics.path_length(SQUARE_WALK) == pytest.approx(14.0)
    assert metrics.turn_points(SQUARE_WALK) == 3
    assert list(metrics.turn_point_indices(SQUARE_WALK)) == [1, 2, 3]
    assert np.degrees(metrics.turning_angles(SQUARE_WALK)) == pytest.approx([90, 90, 90])


def test_turn_threshold_follows_the_thesis_rule():
    """A bend of 4 degrees is not a turn at 5 degrees; one of 6 is (arccos of the normalised dot)."""
    for bend, expected in ((4.0, 0), (6.0, 1)):
        a = math.radians(bend)
        path = np.array([[0, 0], [1, 0], [1 + math.cos(a), math.sin(a)]])
        assert metrics.turn_points(path, threshold_deg=5.0) == expected


def test_repeated_points_are_not_turns():
    path = np.array([[0, 0], [1, 0], [1, 0], [2, 0]], dtype=float)
    assert metrics.turn_points(path) == 0
    assert metrics.max_curvature(path) == 0.0


def test_circle_curvature_and_aol_are_one_over_radius():
    radius = 4.0
    t = np.linspace(0, np.pi, 400)
    arc = radius * np.stack([np.cos(t), np.sin(t)], axis=1)
    assert metrics.max_curvature(arc) == pytest.approx(1 / radius, rel=1e-3)
    assert metrics.angle_over_length(arc) == pytest.approx(1 / radius, rel=1e-2)
    assert metrics.normalized_curvature(arc) == pytest.approx(1 / radius**2, rel=1e-2)
    assert metrics.path_length(arc) == pytest.approx(np.pi * radius, rel=1e-4)


def test_cusps_count_only_sharp_reversals():
    right_angle = np.array([[0, 0], [1, 0], [1, 1]], dtype=float)
    hairpin = np.array([[0, 0], [1, 0], [0, 0.3]], dtype=float)
    assert metrics.cusps(right_angle) == 1  # 90 > 60
    assert metrics.cusps(hairpin) == 1
    gentle = np.array([[0, 0], [1, 0], [2, 0.5]], dtype=float)
    assert metrics.cusps(gentle) == 0


def test_resample_keeps_vertices_and_step():
    dense = densify(SQUARE_WALK, 0.1)
    assert metrics.path_length(dense) == pytest.approx(14.0)
    assert metrics.segment_lengths(dense).max() <= 0.1 + 1e-12
    for v in SQUARE_WALK:
        assert np.min(np.linalg.norm(dense - v, axis=1)) < 1e-12
    assert metrics.turn_points(dense) == 3


def _one_box_scene():
    return scenario_from_dict(
        {
            "name": "one-box",
            "world": {"width": 20, "height": 10, "walls": False},
            "obstacles": [{"kind": "box", "min": [9, 0], "max": [11, 5]}],
            "robots": [{"name": "r", "start": [2, 2], "goal": [18, 2]}],
        }
    )


def test_clearance_and_collision_against_a_box():
    s = _one_box_scene()
    over = np.array([[2, 6], [18, 6]], dtype=float)  # 1 m above the box top
    through = np.array([[2, 2], [18, 2]], dtype=float)
    assert metrics.min_clearance(over, s) == pytest.approx(1.0, abs=1e-9)
    assert metrics.collision_free(over, s, radius=0.35)
    assert not metrics.collision_free(over, s, radius=1.2)
    assert metrics.min_clearance(through, s) < 0
    assert not metrics.collision_free(through, s, radius=0.35)
    m = metrics.evaluate_path(over, s, 0.35, (18, 6.2), 0.5)
    assert m.reached_goal and m.collision_free and m.turn_points == 0
    assert metrics.mean_clearance(over, s) > 1.0


def test_reached_goal_uses_the_last_point():
    path = np.array([[0, 0], [5, 0], [9.6, 0]])
    assert metrics.reached_goal(path, (10, 0), 0.5)
    assert not metrics.reached_goal(path, (10, 0), 0.3)


# --------------------------------------------------------------------------- properties

coord = st.floats(-50, 50, allow_nan=False, allow_infinity=False)
paths = st.lists(st.tuples(coord, coord), min_size=2, max_size=25).map(lambda p: np.array(p, dtype=float))


def _rigid(path: np.ndarray, angle: float, shift: tuple[float, float]) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    return path @ rot.T + np.asarray(shift)


@settings(max_examples=150, deadline=None)
@given(paths, st.floats(0, 2 * math.pi), coord, coord)
def test_metrics_are_invariant_under_rotation_and_translation(path, angle, dx, dy):
    moved = _rigid(path, angle, (dx, dy))
    assert metrics.path_length(moved) == pytest.approx(metrics.path_length(path), rel=1e-9, abs=1e-9)
    seg = metrics.segment_lengths(path)
    assume(len(seg) == 0 or seg.min() > 1e-3)  # angles at near-zero segments are ill-conditioned
    a0, a1 = metrics.turning_angles(path), metrics.turning_angles(moved)
    assert a1 == pytest.approx(a0, abs=1e-6)
    threshold = math.radians(5.0)
    assume(np.all(np.abs(a0 - threshold) > 1e-5))
    assert metrics.turn_points(moved) == metrics.turn_points(path)
    assert metrics.max_curvature(moved) == pytest.approx(metrics.max_curvature(path), rel=1e-5, abs=1e-6)
    assert metrics.angle_over_length(moved) == pytest.approx(metrics.angle_over_length(path), rel=1e-5, abs=1e-6)


@settings(max_examples=200, deadline=None)
@given(paths)
def test_length_is_at_least_the_endpoint_distance(path):
    assert metrics.path_length(path) >= np.linalg.norm(path[-1] - path[0]) - 1e-9


@settings(max_examples=100, deadline=None)
@given(paths, st.floats(0.05, 5.0))
def test_resampling_keeps_length_and_turn_points(path, step):
    assume(metrics.segment_lengths(path).min() > 1e-3)
    angles = metrics.turning_angles(path)
    assume(np.all(np.abs(angles - math.radians(5.0)) > 1e-6))
    dense = densify(path, step)
    assert metrics.path_length(dense) == pytest.approx(metrics.path_length(path), rel=1e-9, abs=1e-9)
    assert metrics.turn_points(dense) == metrics.turn_points(path)
