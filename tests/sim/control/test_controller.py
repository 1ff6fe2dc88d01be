"""Pure-pursuit controller: real numbers on simple paths, closed loop on the ideal unicycle."""

from __future__ import annotations

import math
from dataclasses import fields, replace

import numpy as np
import pytest

import sim.control.pursuit_kernel as kernel
from sim.control.pursuit import (
    PursuitParams,
    initial_state,
    pack_paths,
    point_at,
    pursuit_step,
    reacquire,
    resample_uniform,
    track_progress,
)
from sim.scene.diffdrive import body_twist, wheel_speeds, wheel_step

R_WHEEL, TRACK, W_MAX = 0.1, 0.5, 15.0
P = PursuitParams()


def drive(paths, poses, params=P, dt=0.04, t_max=120.0):
    """Closed loop on the twin; returns trajectory (T, R, 3), commands (T, R, 2) and final state."""
    ps = pack_paths(paths)
    st = initial_state(ps)
    pose = np.array(poses, dtype=float)
    speed = np.zeros(len(pose))
    traj, cmds = [pose.copy()], []
    for _ in range(int(t_max / dt)):
        cmd, st = pursuit_step(params, ps, st, pose, speed, dt)
        w = wheel_speeds(cmd.v, cmd.omega, R_WHEEL, TRACK, W_MAX)
        pose, speed, _ = wheel_step(pose, w, R_WHEEL, TRACK, dt)
        traj.append(pose.copy())
        cmds.append(np.column_stack([cmd.v, cmd.omega]))
        if st.arrived.all():
            break
    return np.array(traj), np.array(cmds), st, ps


def test_wheel_speeds_invert_eq_3_9():
    w = wheel_speeds(np.array([1.0, 0.0, 0.5]), np.array([0.0, 1.0, 0.4]), R_WHEEL, TRACK, W_MAX)
    # straight: both wheels v / r; spin: -/+ omega D / 2r
    np.testing.assert_allclose(w[0], [10.0, 10.0])
    np.testing.assert_allclose(w[1], [-2.5, 2.5])
    v, om = body_twist(w, R_WHEEL, TRACK)
    np.testing.assert_allclose(v, [1.0, 0.0, 0.5])
    np.testing.assert_allclose(om, [0.0, 1.0, 0.4])


def test_saturation_scales_both_wheels_and_keeps_curvature():
    v, om = np.array([2.0]), np.array([3.0])  # wheels would be 12.5 and 27.5 rad/s
    w = wheel_speeds(v, om, R_WHEEL, TRACK, W_MAX)
    assert np.abs(w).max() == pytest.approx(W_MAX)
    v2, om2 = body_twist(w, R_WHEEL, TRACK)
    assert om2[0] / v2[0] == pytest.approx(om[0] / v[0])


def test_resample_uniform_spacing_and_end():
    p = resample_uniform(np.array([[0, 0], [1.05, 0], [1.05, 1.0]]), 0.1)
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert np.allclose(steps[:-1], 0.1, atol=0.06)  # corners cut by at most half a step
    np.testing.assert_allclose(p[-1], [1.05, 1.0])
    assert steps.sum() == pytest.approx(2.05, abs=0.05)


def test_square_path_closed_loop_tracks_and_stops_without_oscillation():
    path = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    traj, cmds, st, ps = drive([path], [[0, 0, 0]])
    assert st.arrived.all()
    end = traj[-1, 0, :2]
    assert np.linalg.norm(end - [0, 10]) < P.goal_tolerance
    driven = np.linalg.norm(np.diff(traj[:, 0, :2], axis=0), axis=1).sum()
    assert driven == pytest.approx(30.0, rel=0.05)  # pure pursuit cuts the two corners a little
    # time at cruise speed, plus the slow-downs at the corners and the goal
    t = len(cmds) * 0.04
    assert 30.0 < t < 30.0 * 1.3
    # once arrived the command stays exactly zero
    ps_state = st
    pose = traj[-1]
    for _ in range(20):
        cmd, ps_state = pursuit_step(P, ps, ps_state, pose, np.zeros(1), 0.04)
        assert cmd.v[0] == 0.0 and cmd.omega[0] == 0.0


def test_straight_line_cruise_speed_and_zero_cross_track():
    traj, cmds, st, _ = drive([np.array([[0, 0], [20, 0]], float)], [[0, 0, 0]])
    v = cmds[:, 0, 0]
    assert v.max() == pytest.approx(P.cruise_speed)
    assert np.abs(traj[:, 0, 1]).max() < 1e-9
    # acceleration limit: ramps up at max_accel
    assert v[0] == pytest.approx(P.max_accel * 0.04)


def test_rotates_in_place_when_the_path_starts_behind():
    ps = pack_paths([np.array([[0, 0], [-10, 0]], float)])
    cmd, st = pursuit_step(P, ps, initial_state(ps), np.array([[0, 0, 0.0]]), np.zeros(1), 0.04)
    assert st.rotating[0] and cmd.v[0] == 0.0 and abs(cmd.omega[0]) > 0.2
    # and with the path slightly to the left it does not rotate, it curves left
    ps = pack_paths([np.array([[0, 0], [10, 1.0]], float)])
    cmd, st = pursuit_step(P, ps, initial_state(ps), np.array([[0, 0, 0.0]]), np.zeros(1), 0.04)
    assert not st.rotating[0] and cmd.omega[0] >= 0.0


def test_robot_facing_away_turns_around_then_reaches_goal():
    traj, cmds, st, _ = drive([np.array([[0, 0], [-8, 0]], float)], [[0, 0, 0.0]])
    assert st.arrived.all()
    assert traj[-1, 0, 0] == pytest.approx(-8.0, abs=P.goal_tolerance)
    # it turned in place first: no forward motion until the heading is close
    first_move = np.argmax(cmds[:, 0, 0] > 0)
    assert abs(math.remainder(traj[first_move, 0, 2] - math.pi, 2 * math.pi)) < P.rotate_exit_rad + 0.05


def test_lookahead_scales_with_speed_and_is_clamped():
    ps = pack_paths([np.array([[0, 0], [50, 0]], float)])
    st = initial_state(ps)
    pose = np.array([[0, 0, 0.0]])
    for speed, expect in [(0.0, P.lookahead_min), (1.0, P.lookahead_time), (10.0, P.lookahead_max)]:
        cmd, _ = pursuit_step(P, ps, st, pose, np.array([speed]), 0.04)
        assert cmd.target[0, 0] == pytest.approx(expect)


def test_curvature_regulated_speed_slows_in_tight_turns():
    # a circle of radius 1 m (below min_turn_radius): steady speed about cruise * r / r_min
    a = np.linspace(0, 2 * np.pi, 400)
    circle = np.column_stack([np.sin(a), 1 - np.cos(a)])
    traj, cmds, _, _ = drive([circle], [[0, 0, 0.0]], t_max=4.0)
    v_mid = cmds[len(cmds) // 2 :, 0, 0]
    assert v_mid.max() < 0.8 * P.cruise_speed
    assert v_mid.min() >= P.regulated_min_speed - 1e-9


def test_approach_slows_down_but_keeps_minimum_speed():
    traj, cmds, st, _ = drive([np.array([[0, 0], [5, 0]], float)], [[0, 0, 0.0]])
    v = cmds[:, 0, 0]
    x = traj[:-1, 0, 0]
    near = (x > 5 - P.approach_distance + 0.3) & (v > 0)
    assert near.any() and v[near].max() < P.cruise_speed
    assert v[v > 0][-1] >= P.min_approach_speed - 1e-9


def test_progress_does_not_jump_to_a_nearby_later_part_of_a_looping_path():
    # hairpin: out along y=0, back along y=0.8; at (5, 0.45) the return leg is nearer
    hairpin = np.array([[0, 0], [10, 0], [10, 0.8], [0, 0.8]], float)
    ps = pack_paths([hairpin])
    prog, cross = track_progress(ps, np.array([[5.0, 0.45]]), np.array([4.9]), P, max_advance=1.0)
    assert prog[0] == pytest.approx(5.0, abs=0.1)
    assert cross[0] == pytest.approx(0.45, abs=1e-6)
    # and a closed loop on the hairpin ends at its end, having driven the whole of it
    traj, _, st, _ = drive([hairpin], [[0, 0, 0.0]], t_max=60)
    assert st.arrived.all() and np.linalg.norm(traj[-1, 0, :2] - [0, 0.8]) < P.goal_tolerance
    assert traj[:, 0, 0].max() > 9.0


def test_progress_never_goes_back_and_is_rate_limited():
    ps = pack_paths([np.array([[0, 0], [10, 0]], float)])
    prog, _ = track_progress(ps, np.array([[2.0, 0.0]]), np.array([5.0]), P, max_advance=0.2)
    assert prog[0] == 5.0
    prog, _ = track_progress(ps, np.array([[5.9, 0.0]]), np.array([5.0]), P, max_advance=0.2)
    assert prog[0] == pytest.approx(5.2)


def test_vectorised_over_robots_matches_one_at_a_time():
    paths = [np.array([[0, 0], [10, 0], [10, 10]], float), np.array([[0, 0], [0, -7]], float)]
    poses = [[0.3, 0.2, 0.1], [0.1, 0.0, -1.2]]
    together, _, _, _ = drive(paths, poses, t_max=5.0)
    for r in range(2):
        alone, _, _, _ = drive([paths[r]], [poses[r]], t_max=5.0)
        n = min(len(alone), len(together))
        np.testing.assert_allclose(together[:n, r], alone[:n, 0], atol=1e-12)


def test_point_at_interpolates_arc_length():
    ps = pack_paths([np.array([[0, 0], [3, 0], [3, 4]], float)])
    p, t = point_at(ps, np.array([5.0]))
    np.testing.assert_allclose(p[0], [3.0, 2.0], atol=1e-9)
    np.testing.assert_allclose(t[0], [0.0, 1.0], atol=1e-9)


def test_kernel_parameter_vector_holds_every_field_by_name():
    p = PursuitParams(cruise_speed=0.7, window_ahead=2.5)
    assert sorted(kernel.PARAM_NAMES) == sorted(f.name for f in fields(PursuitParams))
    assert p.vector[kernel.CRUISE] == 0.7 and p.vector[kernel.WIN_AHEAD] == 2.5
    assert p.vector[kernel.ROT_EXIT] == p.rotate_exit_rad and replace(p, max_decel=3.0).vector[kernel.DECEL] == 3.0


def test_lateral_offset_shifts_the_lookahead_point_left_of_the_path():
    ps = pack_paths([np.array([[0, 0], [0, 20]], float)])  # heading +y: left is -x
    pose = np.array([[0, 0, math.pi / 2]])
    cmd, _ = pursuit_step(P, ps, initial_state(ps), pose, np.zeros(1), 0.04, np.array([0.5]))
    np.testing.assert_allclose(cmd.target[0], [-0.5, P.lookahead_min], atol=1e-12)
    assert cmd.omega[0] > 0.0 and cmd.alpha[0] > 0.0  # it steers left towards the shifted point


def test_a_one_point_path_arrives_at_once_without_nan():
    ps = pack_paths([np.array([[2.0, 3.0]])])
    assert ps.length[0] == 0.0
    cmd, st = pursuit_step(P, ps, initial_state(ps), np.array([[2.05, 3.0, 1.0]]), np.zeros(1), 0.04)
    assert st.arrived[0] and not st.rotating[0] and cmd.v[0] == 0.0 and cmd.omega[0] == 0.0
    np.testing.assert_allclose(cmd.target[0], [2.0, 3.0])
    assert cmd.cross_track[0] == pytest.approx(0.05) and cmd.remaining[0] == 0.0


def test_reacquire_moves_progress_back_to_the_nearest_point_not_beyond_it():
    ps = pack_paths([np.array([[0, 0], [10, 0]], float), np.array([[0, 5], [10, 5]], float)])
    st = replace(initial_state(ps), progress=np.array([6.0, 6.0]))
    pose = np.array([[3.02, 0.4, 0.0], [8.0, 5.0, 0.0]])
    new = reacquire(ps, st, pose, np.array([True, True]))
    np.testing.assert_allclose(new.progress, [3.0, 6.0])  # robot 1 is ahead: stays at its progress
    assert reacquire(ps, st, pose, np.array([False, True])).progress[0] == 6.0
