"""Rangefinder avoidance: yield, safety stop and the thesis' random turn on synthetic ray readings.

Readings come from an exact 2-D ray caster (discs for robots, boxes for shelves) laid out
like the robot model's fan (sim.scene.robot.ray_layout), so the numbers are what MuJoCo's
rangefinders would report.
"""

from __future__ import annotations

import numpy as np
import pytest

from epso.scenario import RobotConfig
from sim.avoidance import (
    ESCAPE,
    TRACK,
    TURN,
    AvoidanceParams,
    RayGeometry,
    avoid_step,
    classify_hits,
    hit_points,
    initial_avoidance,
)
from sim.scene.robot import ray_layout

CFG = RobotConfig()
LAYOUT = ray_layout(CFG)
RAYS = RayGeometry(LAYOUT.angles, LAYOUT.sectors, CFG.radius)
RADIUS = CFG.radius


def cast(poses, boxes=(), ray_range=CFG.ray_range):
    """(R, K) distances from each robot's rim along its rays to the first disc or box; -1 = none."""
    poses = np.asarray(poses, float)
    R, K = len(poses), len(RAYS.angles)
    out = np.full((R, K), -1.0)
    for r in range(R):
        x, y, yaw = poses[r]
        for k, a in enumerate(RAYS.angles):
            dx, dy = np.cos(yaw + a), np.sin(yaw + a)
            ox, oy = x + RADIUS * dx, y + RADIUS * dy
            best = np.inf
            for j in range(R):
                if j == r:
                    continue
                cx, cy = poses[j, 0] - ox, poses[j, 1] - oy
                b = cx * dx + cy * dy
                c = cx * cx + cy * cy - RADIUS**2
                disc = b * b - c
                if disc >= 0 and b - np.sqrt(disc) >= 0:
                    best = min(best, b - np.sqrt(disc))
            for x0, y0, x1, y1 in boxes:
                with np.errstate(divide="ignore", invalid="ignore"):
                    tx = np.sort([(x0 - ox) / dx, (x1 - ox) / dx]) if dx else np.array([-np.inf, np.inf])
                    ty = np.sort([(y0 - oy) / dy, (y1 - oy) / dy]) if dy else np.array([-np.inf, np.inf])
                if not dx and not x0 <= ox <= x1 or not dy and not y0 <= oy <= y1:
                    continue
                t0, t1 = max(tx[0], ty[0]), min(tx[1], ty[1])
                if t1 >= max(t0, 0):
                    best = min(best, max(t0, 0))
            if best <= ray_range:
                out[r, k] = best
    return out


def step(params, state, poses, v, boxes=(), rng=None, dt=0.04):
    poses = np.asarray(poses, float)
    v = np.asarray(v, float)
    return avoid_step(params, state, RAYS, cast(poses, boxes), poses, v, np.zeros_like(v), dt,
                      rng or np.random.default_rng(0))


def test_caster_reads_known_distances():
    d = cast([[0, 0, 0], [3, 0, np.pi]])
    front = np.argmin(np.abs(RAYS.angles))
    # rim to rim: 3 m between centres minus two radii, for the ray nearest straight ahead
    assert d[0, front] == pytest.approx(3 - 2 * RADIUS, abs=0.02)


def test_hits_are_classified_as_robots_or_static():
    poses = np.array([[0, 0, 0], [3, 0, np.pi]])
    boxes = [(-5, 1.5, 5, 2.0)]  # a shelf to the left of both
    lx, ly, hit = hit_points(cast(poses, boxes), RAYS)
    who = classify_hits(lx, ly, hit, poses, RADIUS)
    front = np.argmin(np.abs(RAYS.angles))
    assert who[0, front] == 1 and who[1, front] == 0
    left = np.argmax(RAYS.angles)  # about +84 deg, sees the shelf
    assert hit[0, left] and who[0, left] == -1


def test_none_mode_changes_nothing():
    p = AvoidanceParams(mode="none")
    v, w, st = step(p, initial_avoidance(2), [[0, 0, 0], [1.0, 0, np.pi]], [1.0, 1.0])
    np.testing.assert_array_equal(v, [1.0, 1.0])


def test_safety_stop_for_a_shelf_right_ahead_but_not_for_one_alongside():
    p = AvoidanceParams()
    ahead = [(0.35 + 0.2, -2, 3, 2)]  # a shelf face 0.2 m in front of the chassis
    v, w, st = step(p, initial_avoidance(1), [[0, 0, 0]], [1.0], ahead)
    assert st.stopped[0] and v[0] == 0.0 and w[0] == 0.0
    alongside = [(-5, 0.4, 5, 1.0)]  # a wall 0.4 m left of the centre: passing it is fine
    v, w, st = step(p, initial_avoidance(1), [[0, 0, 0]], [1.0], alongside)
    assert not st.stopped[0] and v[0] == pytest.approx(1.0)


def test_slows_down_for_a_shelf_within_slow_gap():
    p = AvoidanceParams()
    box = [(0.35 + 0.65, -2, 3, 2)]  # gap 0.65 m: between stop_gap and slow_gap
    v, _, st = step(p, initial_avoidance(1), [[0, 0, 0]], [1.0], box)
    expect = (0.65 - p.stop_gap) / (p.slow_gap - p.stop_gap)
    assert not st.stopped[0] and v[0] == pytest.approx(expect, abs=0.03)


def test_head_on_lower_priority_steps_aside_and_creeps_higher_keeps_going():
    p = AvoidanceParams()
    poses = [[0, 5, 0], [4.0, 5, np.pi]]
    st = initial_avoidance(2)
    v, w, st = step(p, st, poses, [1.0, 1.0])
    assert v[0] == pytest.approx(1.0)  # robot 0 has priority
    assert st.yielding[1] and not st.yielding[0]
    assert v[1] == pytest.approx(p.creep_speed)
    assert st.side[1] != 0 and abs(st.offset[1]) == pytest.approx(p.offset_rate * 0.04)
    # the offset builds up to yield_offset, and decays once the other robot is gone
    for _ in range(200):
        v, w, st = step(p, st, poses, [1.0, 1.0])
    assert abs(st.offset[1]) == pytest.approx(p.yield_offset)
    gone = [[-50, 5, 0], [4.0, 5, np.pi]]
    for _ in range(int((p.hold_time + p.yield_offset / p.offset_rate) / 0.04) + 5):
        v, w, st = step(p, st, gone, [1.0, 1.0])
    assert not st.yielding[1] and st.offset[1] == pytest.approx(0.0)
    assert v[1] == pytest.approx(1.0)


def test_crossing_lower_priority_slows_then_waits_while_the_other_passes():
    p = AvoidanceParams()
    # robot 0 crosses ahead of robot 1, left to right in robot 1's view, on a collision course
    # (closest approach 0.7 m in 1.5 s at both robots' intended 1 m/s): robot 1 waits
    v, w, st = step(p, initial_avoidance(2), [[2.0, 1.0, -np.pi / 2], [0, 0, 0]], [1.0, 1.0])
    assert st.yielding[1] and v[1] == 0.0 and w[1] == 0.0
    assert v[0] == pytest.approx(1.0) and not st.yielding[0]
    # a crossing that clears by far (closest approach 1.8 m, not in our lane) needs no yielding
    v, w, st = step(p, initial_avoidance(2), [[4.0, 1.5, -np.pi / 2], [0, 0, 0]], [1.0, 1.0])
    assert not st.yielding[1] and v[1] == pytest.approx(1.0)


def test_following_slows_with_the_gap():
    p = AvoidanceParams()
    v, w, st = step(p, initial_avoidance(2), [[3.2, 0.0, 0.0], [0, 0, 0]], [1.0, 1.0])
    gap = 3.2 - 2 * RADIUS
    assert st.yielding[1] and v[1] == pytest.approx((gap - p.wait_gap) / (p.yield_range - p.wait_gap))


def test_yielder_backs_off_when_it_blocks_the_other_robots_safety_stop():
    p = AvoidanceParams()
    # robot 1 sits 0.2 m in front of robot 0 (which is stopped because of it), crosswise
    poses = [[0.0, 0.0, 0.0], [0.35 + 0.2 + 0.35, 0.0, 2 * np.pi / 3]]
    v, w, st = step(p, initial_avoidance(2), poses, [1.0, 1.0])
    assert st.stopped[0] and v[0] == 0.0
    v, w, st = step(p, st, poses, [1.0, 1.0])
    assert v[1] == pytest.approx(-p.backoff_speed)


def test_thesis_mode_turns_randomly_until_free_then_escapes_and_rejoins():
    p = AvoidanceParams(mode="thesis")
    shelf = [(0.35 + 1.0, -0.5, 2.5, 0.5)]  # 1 m ahead, narrow
    rng = np.random.default_rng(3)
    pose = np.array([[0.0, 0.0, 0.0]])
    st = initial_avoidance(1)
    v, w, st = step(p, st, pose, [1.0], shelf, rng)
    assert st.phase[0] == TURN and v[0] == 0.0 and abs(w[0]) == pytest.approx(p.turn_rate)
    turn = st.turn_dir[0]
    # turn in place (integrate the yaw) until the front sector is clear
    for _ in range(200):
        pose[0, 2] += w[0] * 0.04
        v, w, st = step(p, st, pose, [1.0], shelf, rng)
        if st.phase[0] != TURN:
            break
    assert st.phase[0] == ESCAPE and v[0] == pytest.approx(p.escape_speed) and w[0] == 0.0
    assert np.sign(pose[0, 2]) == turn
    for _ in range(int(p.escape_distance / (p.escape_speed * 0.04)) + 2):
        v, w, st = step(p, st, pose, [1.0], (), rng)
    assert st.phase[0] == TRACK and v[0] == pytest.approx(1.0)


def test_thesis_turn_direction_comes_from_the_trial_rng():
    p = AvoidanceParams(mode="thesis")
    shelf = [(0.35 + 1.0, -0.5, 2.5, 0.5)]
    dirs = []
    for seed in range(12):
        _, _, st = step(p, initial_avoidance(1), [[0, 0, 0]], [1.0], shelf, np.random.default_rng(seed))
        dirs.append(st.turn_dir[0])
    assert set(dirs) == {-1.0, 1.0}
    _, _, a = step(p, initial_avoidance(1), [[0, 0, 0]], [1.0], shelf, np.random.default_rng(5))
    _, _, b = step(p, initial_avoidance(1), [[0, 0, 0]], [1.0], shelf, np.random.default_rng(5))
    assert a.turn_dir[0] == b.turn_dir[0]


def test_head_on_step_aside_goes_away_from_where_the_other_robot_passes():
    p = AvoidanceParams()
    # robot 0 comes down robot 1's line, 0.4 m to robot 1's left (robot 1 faces -x)
    _, _, st = step(p, initial_avoidance(2), [[0, 5, 0], [3.0, 5.4, np.pi]], [1.0, 1.0])
    assert st.yielding[1] and st.side[1] == -1.0  # so robot 1 steps to its right
    _, _, st = step(p, initial_avoidance(2), [[0, 5.4, 0], [3.0, 5.0, np.pi]], [1.0, 1.0])
    assert st.side[1] == 1.0
