"""The standard navigation metrics (sim.trial.standard_metrics, epso.maps.shortest): worked numbers, and
their place in result.json, the results export and the report's metrics."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from epso.maps.shortest import shortest_free_length
from epso.scenario import load_scenario
from sim.trial import run_settings, run_trial
from sim.trial.metrics import TrialBuffers
from sim.trial.standard_metrics import standard_metrics

STANDARD = ("optimal_length_m", "spl", "barn_score", "jerk_linear", "jerk_angular", "min_ttc_s", "proximity_time_s")
WALL = """
name: one-wall
world: {width: 20, height: 20, walls: true}
obstacles:
  - {kind: box, name: wall, min: [9, 0], max: [11, 14]}
robots:
  - {name: robot1, start: [5, 5], goal: [15, 5]}
"""


def test_shortest_length_is_the_any_angle_detour(tmp_path) -> None:
    f = tmp_path / "w.yaml"
    f.write_text(WALL)
    s = load_scenario(f)
    c = 0.35
    # around the inflated corner (8.65, 14.35) -> (11.35, 14.35): two diagonals and the top edge
    corner = math.hypot(8.65 - 5, 14.35 - 5)
    assert shortest_free_length(s, (5, 5), (15, 5), c) == pytest.approx(2 * corner + 2.7, abs=1e-4)
    assert shortest_free_length(s, (2, 16), (18, 16), c) == pytest.approx(16.0)  # the straight line is free
    open_world = load_scenario("thesis-env1")
    r = open_world.robots[0]
    from sim.trial.nav_metrics import optimal_length

    any_angle = shortest_free_length(open_world, r.start, r.goal, c)
    # never above the grid path pulled taut (sim.trial.nav_metrics), never below the straight line
    assert math.dist(r.start, r.goal) <= any_angle <= optimal_length(open_world, r.start, r.goal, c) + 1e-9


def _buffers(pos: np.ndarray, yaw: np.ndarray, speed: np.ndarray) -> TrialBuffers:
    b = TrialBuffers.allocate(len(pos), pos.shape[1])
    for p, y, v in zip(pos, yaw, speed, strict=True):
        b.record(p, np.zeros(pos.shape[1]), y, v)
    return b


def test_ttc_proximity_spl_and_barn_on_a_worked_example() -> None:
    # two robots 10 m apart drive at each other at 1 m/s for 3 s (dt 0.1), then stop 4 m apart
    dt, T = 0.1, 50
    t = np.arange(T) * dt
    x = np.minimum(t, 3.0)
    pos = np.stack([np.stack([x, np.zeros(T)], 1), np.stack([10 - x, np.zeros(T)], 1)], 1)
    yaw = np.tile([0.0, math.pi], (T, 1))
    speed = np.tile(np.where(t < 3.0, 1.0, 0.0)[:, None], (1, 2))
    full = load_scenario("thesis-env1")
    s = dataclasses.replace(full, robots=full.robots[:2])
    m = standard_metrics(s, _buffers(pos, yaw, speed), dt, 0.35, 1.5, np.array([True, False]),
                         np.array([40.0, np.inf]), np.array([100.0, 3.0]))
    # velocities are backward differences: at t = 3 s they are 4 m apart, still closing at 2 m/s
    assert m.min_ttc_s == pytest.approx([(4.0 - 0.7) / 2, (4.0 - 0.7) / 2])
    assert m.proximity_time_s == pytest.approx([0.0, 0.0])  # a 3.3 m gap never comes within 0.5 m
    opt = m.optimal_length_m[0]
    assert m.spl == pytest.approx([opt / 100.0, 0.0])
    ot = opt / 1.5
    assert m.barn_score == pytest.approx([ot / max(40.0, 2 * ot), 0.0])
    assert m.jerk_linear[0] == pytest.approx(2 * 1.0 / dt)  # the stop: a unit step in speed, twice differenced


def test_every_robot_of_a_result_has_them(tmp_path) -> None:
    r = run_trial("thesis-env1", "mpso", 0, settings=run_settings(dynamics="kinematic"))
    for robot in r.to_dict()["robots"]:
        assert all(isinstance(robot[k], float) for k in STANDARD), robot
        assert 0.0 <= robot["spl"] <= 1.0 and robot["min_ttc_s"] > 0
        if robot["status"] == "success":
            assert robot["spl"] == pytest.approx(robot["optimal_length_m"] / robot["executed_length_m"], abs=1e-6)
    from sim.report.metrics import BY_NAME, drive_values

    assert {"spl", "barn_score", "jerk_linear", "jerk_angular", "min_ttc_s", "proximity_time_s"} <= set(BY_NAME)
    values = drive_values(r.to_dict()["robots"][0], arrived=True)
    assert values["spl"] == r.robots[0].spl
