"""The kinematic twin: exact unicycle arcs, and agreement with MuJoCo on an easy scene."""

from __future__ import annotations

import math

import numpy as np
import pytest

from epso.scenario import scenario_from_dict
from sim.backends.drive_energy import DriveModel
from sim.scene.diffdrive import quaternion_from_yaw, unicycle_step, wheel_step
from sim.trial import run_settings, run_trial

EASY = {
    "name": "easy-twin",
    "world": {"width": 20, "height": 20},
    "obstacles": [{"kind": "box", "name": "shelf", "min": [8, 7], "max": [12, 13]}],
    "robots": [{"name": "r1", "start": [3, 10], "goal": [17, 10]}, {"name": "r2", "start": [3, 3], "goal": [17, 3]}],
}


def test_straight_line():
    p = unicycle_step(np.array([[1.0, 2.0, math.pi / 2]]), np.array([2.0]), np.array([0.0]), 0.5)
    np.testing.assert_allclose(p, [[1.0, 3.0, math.pi / 2]], atol=1e-12)


@pytest.mark.parametrize("n", [1, 7, 100])
def test_circle_is_exact_for_any_step(n):
    # v = 1 m/s, w = 1 rad/s: a circle of radius 1 closes after 2 pi seconds, whatever the step
    pose = np.array([[0.0, 0.0, 0.0]])
    quarter = []
    for _ in range(n):
        pose = unicycle_step(pose, np.array([1.0]), np.array([1.0]), 2 * math.pi / n)
        quarter.append(pose.copy())
    np.testing.assert_allclose(pose[0, :2], [0.0, 0.0], atol=1e-9)
    half = unicycle_step(np.array([[0.0, 0.0, 0.0]]), np.array([1.0]), np.array([1.0]), math.pi)
    np.testing.assert_allclose(half[0], [0.0, 2.0, math.pi], atol=1e-9)


def test_wheel_step_follows_eq_3_9():
    # right wheel faster: turn left; v = r (wr + wl) / 2, w = r (wr - wl) / D
    pose, v, w = wheel_step(np.array([[0.0, 0.0, 0.0]]), np.array([[8.0, 12.0]]), 0.1, 0.5, 0.01)
    assert v[0] == pytest.approx(1.0) and w[0] == pytest.approx(0.8)
    assert pose[0, 1] > 0


def test_quaternion_from_yaw_is_mujoco_order():
    q = quaternion_from_yaw(np.array([0.0, math.pi]))
    np.testing.assert_allclose(q, [[1, 0, 0, 0], [0, 0, 0, 1]], atol=1e-12)


def test_drive_model_work_is_damping_rolling_and_inertia():
    """Constant wheel rates pay damping and rolling resistance; a speed-up also pays the inertia."""
    m = DriveModel(np.array([[0.5, 0.1], [0.1, 0.5]]), damping=0.02, rolling=0.01, max_torque=6.0)
    steady = m.tick_work(np.full((1, 2), 10.0), np.full((1, 2), 10.0), 0.04)
    assert steady[0] == pytest.approx(2 * (0.02 * 100 + 0.01 * 10) * 0.04)
    up = m.tick_work(np.zeros((1, 2)), np.full((1, 2), 1.0), 1.0)  # tau = 0.6/1 + 0.02*0.5 + 0.01
    assert up[0] == pytest.approx(2 * (0.6 + 0.01 + 0.01) * 0.5 * 1.0)
    assert m.tick_work(np.zeros((1, 2)), np.full((1, 2), 100.0), 0.04)[0] == pytest.approx(2 * 6.0 * 50 * 0.04)


def test_twin_agrees_with_mujoco_within_5_percent_on_an_easy_scene():
    s = scenario_from_dict(EASY)
    physics = run_trial(s, "epso-safe", 0, settings=run_settings(dynamics="mujoco"))
    twin = run_trial(s, "epso-safe", 0, settings=run_settings(dynamics="kinematic"))
    assert physics.status == twin.status == "success"
    for p, k in zip(physics.robots, twin.robots, strict=True):
        assert k.executed_length_m == pytest.approx(p.executed_length_m, rel=0.05)
        assert k.time_to_goal_s == pytest.approx(p.time_to_goal_s, rel=0.05)
        assert k.energy_j == pytest.approx(p.energy_j, rel=0.3)  # one quantity: the wheels' ∫|τ·ω|dt
        assert k.shelf_contacts == 0
    assert twin.dynamics == "kinematic"
    assert twin.sim_steps < physics.sim_steps  # the twin takes one step per control tick


def test_twin_reports_geometric_overlap_as_contact():
    into_wall = [np.array([[5, 5], [9.8, 5]], float)]
    wall = {"name": "wall", "world": {"width": 10, "height": 10},
            "robots": [{"name": "r1", "start": [5, 5], "goal": [8, 5], "heading_deg": 0}]}
    r = run_trial(scenario_from_dict(wall), "into-wall", 0,
                  settings=run_settings(dynamics="kinematic", avoidance="none", stuck_time_s=3), plan=into_wall)
    # no contact forces: the twin drives into the wall, and the overlap is reported
    assert r.status == "collision" and r.robots[0].shelf_contacts == 1
    assert r.robots[0].final_position[0] == pytest.approx(9.8, abs=0.3)
