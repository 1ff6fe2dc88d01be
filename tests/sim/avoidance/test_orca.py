"""ORCA math (sim.avoidance.orca_solver) against the paper's properties: reciprocity, no contact head-on and in
the antipodal circle, obstacle lines, the 3-D fallback, and the diff-drive point mapping."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import sim.avoidance.orca_solver as orca
from sim.avoidance.orca_solver import OrcaParams

R = 0.35
NO_BOXES = np.zeros((0, 4))
NO_CIRCLES = np.zeros((0, 3))


def _preferred(pos: np.ndarray, goals: np.ndarray, vmax: float) -> np.ndarray:
    to = goals - pos
    d = np.linalg.norm(to, axis=1, keepdims=True)
    return to / np.maximum(d, 1e-9) * np.minimum(vmax, d)


def _holonomic_run(start: np.ndarray, goals: np.ndarray, params: OrcaParams, dt: float = 0.1, steps: int = 800,
                   boxes: np.ndarray = NO_BOXES) -> tuple[np.ndarray, float]:
    """Discs integrating their ORCA velocities exactly; returns final positions and the
    smallest centre distance seen."""
    pos, vel = start.astype(float).copy(), np.zeros_like(start, dtype=float)
    sep = np.inf
    for _ in range(steps):
        vel = orca.orca_velocities(params, pos, vel, _preferred(pos, goals, params.max_speed), R, dt, boxes,
                                   NO_CIRCLES)
        pos = pos + vel * dt
        d = np.linalg.norm(pos[:, None] - pos[None], axis=2) + np.eye(len(pos)) * 1e9
        sep = min(sep, float(d.min()))
        if np.linalg.norm(pos - goals, axis=1).max() < 0.05:
            break
    return pos, sep


HOLO = OrcaParams(offset=0.0, safety=0.0, max_speed=1.0, time_horizon=3.0)
EXACT = OrcaParams(offset=0.0, safety=0.0, max_speed=1.0, time_horizon=3.0, keep_right_rad=0.0)
"""No keep-right bias: the preferred velocity is taken as it is."""


def test_head_on_keeps_two_radii_and_arrives() -> None:
    start = np.array([[0.0, 0.0], [10.0, 0.0]])
    goals = start[::-1].copy()
    pos, sep = _holonomic_run(start, goals, HOLO)
    assert sep >= 2 * R - 1e-6, sep
    assert sep < 2 * R + 0.5  # they did have to pass each other closely, not wander off
    assert np.linalg.norm(pos - goals, axis=1).max() < 0.05


def test_antipodal_circle_of_eight_all_arrive_without_contact() -> None:
    ang = np.arange(8) * (2 * np.pi / 8)
    start = 6.0 * np.column_stack([np.cos(ang), np.sin(ang)])
    goals = -start
    # 2 cm of safety radius: in the crush at the centre the linear program is infeasible for a
    # few ticks and the 3-D fallback violates the cones least, not at all (the paper's caveat)
    pos, sep = _holonomic_run(start, goals, replace(HOLO, safety=0.02), steps=1000)
    assert sep >= 2 * R, sep
    assert np.linalg.norm(pos - goals, axis=1).max() < 0.05


def test_reciprocity_each_robot_takes_half_the_change() -> None:
    # head-on with a small lateral offset: both must change velocity
    pos = np.array([[0.0, 0.0], [4.0, 0.1]])
    vel = np.array([[1.0, 0.0], [-1.0, 0.0]])
    new = orca.orca_velocities(EXACT, pos, vel, vel.copy(), R, 0.1, NO_BOXES, NO_CIRCLES)
    dv_a, dv_b = new[0] - vel[0], new[1] - vel[1]
    assert np.linalg.norm(dv_a) > 0.05
    np.testing.assert_allclose(dv_a, -dv_b, atol=1e-9)  # equal and opposite
    # together they make exactly the full change u the pair needs
    line = orca.agent_lines(pos[0], vel[0], pos[1:], vel[1:], np.array([2 * R]), 3.0, 0.1, 1.0)[0]
    u_full = line[:2] - vel[0]
    np.testing.assert_allclose(dv_a - dv_b, u_full, atol=1e-9)
    # and the new relative velocity lies exactly on the boundary of the truncated cone
    rel_pos, rel_vel = pos[1] - pos[0], new[0] - new[1]
    t = np.linspace(0.01, 3.0, 3000)
    miss = np.linalg.norm(rel_pos[None] - rel_vel[None] * t[:, None], axis=1).min()
    assert miss == pytest.approx(2 * R, abs=2e-3)


def test_a_robot_that_does_not_avoid_leaves_it_all_to_the_other() -> None:
    pos = np.array([[0.0, 0.0], [4.0, 0.1]])
    vel = np.array([[1.0, 0.0], [-1.0, 0.0]])
    new = orca.orca_velocities(EXACT, pos, vel, vel.copy(), R, 0.1, NO_BOXES, NO_CIRCLES,
                               active=np.array([True, False]))
    np.testing.assert_allclose(new[1], vel[1])
    line = orca.agent_lines(pos[0], vel[0], pos[1:], vel[1:], np.array([2 * R]), 3.0, 0.1, 1.0)[0]
    np.testing.assert_allclose(new[0] - vel[0], line[:2] - vel[0], atol=1e-9)


def test_obstacle_line_stops_a_robot_at_the_wall() -> None:
    wall = np.array([[3.0, -5.0, 4.0, 5.0]])
    start, goals = np.array([[0.0, 0.0]]), np.array([[8.0, 0.0]])
    params = OrcaParams(offset=0.0, safety=0.0, obstacle_horizon=1.0)
    pos, _ = _holonomic_run(start, goals, params, steps=300, boxes=wall)
    assert pos[0, 0] <= 3.0 - R + 1e-6
    assert pos[0, 0] > 3.0 - R - 0.1  # it does drive up to the wall


def test_infeasible_lines_fall_back_to_least_violation() -> None:
    # two opposite half-planes that leave no velocity: v_x >= 1 and v_x <= -1
    lines = np.array([[1.0, 0.0, 0.0, -1.0], [-1.0, 0.0, 0.0, 1.0]])
    v = orca.solve(lines, 0, 2.0, np.array([0.5, 0.0]))
    assert abs(v[0]) < 1e-9  # halfway: each violated by 1, the least worst
    # one of them hard: it is kept exactly
    v = orca.solve(lines, 1, 2.0, np.array([0.5, 0.0]))
    assert v[0] == pytest.approx(1.0)


def test_offset_point_mapping_is_exact_inverse() -> None:
    rng = np.random.default_rng(0)
    pose = rng.uniform(-3, 3, (20, 3))
    v, w = rng.uniform(-1, 1, 20), rng.uniform(-2, 2, 20)
    u = orca.holonomic_from_unicycle(pose, v, w, 0.1)
    v2, w2 = orca.unicycle_from_holonomic(pose, u, 0.1)
    np.testing.assert_allclose(v2, v)
    np.testing.assert_allclose(w2, w)


def test_diff_drive_head_on_keeps_two_radii() -> None:
    """Unicycles driven through the offset point: bodies never closer than 2r."""
    params = OrcaParams(offset=0.15, safety=0.0, max_speed=1.0)
    pose = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, np.pi]])
    goals = np.array([[10.0, 0.0], [0.0, 0.0]])
    vel = np.zeros((2, 2))
    dt, sep = 0.04, np.inf
    for _ in range(1200):
        ref = orca.reference_points(pose, params.offset)
        vel = orca.orca_velocities(params, ref, vel, _preferred(ref, goals, 1.0), R, dt, NO_BOXES, NO_CIRCLES)
        v, w = orca.unicycle_from_holonomic(pose, vel, params.offset)
        pose = pose + dt * np.column_stack([v * np.cos(pose[:, 2]), v * np.sin(pose[:, 2]), w])
        sep = min(sep, float(np.linalg.norm(pose[0, :2] - pose[1, :2])))
    assert sep >= 2 * R, sep
    assert np.linalg.norm(orca.reference_points(pose, params.offset) - goals, axis=1).max() < 0.1
