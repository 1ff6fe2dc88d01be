"""Driving tests on the bare robot: speed, spin rate (eq. 3.9), rangefinder readings, parameters."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from epso.scenario import scenario_from_dict
from sim.scene import MAX_TIMESTEP, build_scene
from sim.scene.robot import NO_HIT, ray_layout, robot_geometry


def _bare(robot: dict | None = None, obstacles: list | None = None, heading: float = 0.0,
          walls: bool = False, start=(10.0, 10.0), size=(40, 20)):
    return scenario_from_dict({
        "name": "bare",
        "world": {"width": size[0], "height": size[1], "walls": walls},
        "obstacles": obstacles or [],
        "robots": [{"name": "r", "start": list(start), "goal": [30, 10], "heading_deg": heading}],
        "robot": robot or {},
    })


def _drive(scene, data, wheels: np.ndarray, seconds: float) -> None:
    scene.index.set_wheel_speeds(data, wheels)
    for _ in range(round(seconds / scene.model.opt.timestep)):
        mujoco.mj_step(scene.model, data)


def _no_warnings(data: mujoco.MjData) -> bool:
    return all(w.number == 0 for w in data.warning)


@pytest.mark.parametrize("timestep", [0.002, MAX_TIMESTEP])
def test_commanded_one_metre_per_second_drives_at_one_metre_per_second(timestep: float) -> None:
    scene = build_scene(_bare(), timestep=timestep)
    ix, d = scene.index, scene.make_data()
    wheels = ix.geometry.wheel_speeds(np.array([1.0]), np.array([0.0]))
    _drive(scene, d, wheels, 1.0)  # accelerate
    x0 = ix.poses(d)[0].copy()
    _drive(scene, d, wheels, 4.0)
    x1 = ix.poses(d)[0]
    speed = (x1[0] - x0[0]) / 4.0
    assert speed == pytest.approx(1.0, abs=0.05)
    assert ix.twists(d)[0, 0] == pytest.approx(1.0, abs=0.05)
    assert abs(x1[1] - 10.0) < 0.01 and abs(x1[2]) < 0.01  # straight: no drift, no yaw
    assert _no_warnings(d) and np.isfinite(d.qpos).all()


@pytest.mark.parametrize(
    "robot", [{}, {"wheel_radius": 0.15, "track": 0.6, "mass": 80, "radius": 0.45}], ids=["default", "override"]
)
def test_spin_in_place_yaw_rate_follows_eq_3_9(robot: dict) -> None:
    scene = build_scene(_bare(robot))
    ix, d = scene.index, scene.make_data()
    geo = ix.geometry
    wheels = np.array([[-5.0, 5.0]])  # left back, right forward: counter-clockwise
    expected = geo.wheel_radius / geo.track * (5.0 - -5.0)  # eq. 3.9: w = r/D (w_r - w_l)
    _drive(scene, d, wheels, 1.0)
    yaws, p0 = [], ix.poses(d)[0].copy()
    for _ in range(100):
        _drive(scene, d, wheels, 0.02)
        yaws.append(ix.poses(d)[0, 2])
    rate = np.unwrap(yaws)[-1] - np.unwrap(yaws)[0]
    rate /= 99 * 0.02
    assert rate == pytest.approx(expected, rel=0.10)
    assert np.hypot(*(ix.poses(d)[0, :2] - p0[:2])) < 0.05  # in place
    assert _no_warnings(d)


def test_hard_reversal_at_full_speed_keeps_the_robot_level() -> None:
    scene = build_scene(_bare(start=(5.0, 10.0)))
    ix, d = scene.index, scene.make_data()
    top = ix.geometry.max_wheel_speed
    _drive(scene, d, np.array([[top, top]]), 3.0)
    assert ix.twists(d)[0, 0] == pytest.approx(ix.geometry.max_speed, rel=0.03)
    scene.index.set_wheel_speeds(d, np.array([[-top, -top]]))
    worst_tilt = 0.0
    for _ in range(round(3.0 / scene.model.opt.timestep)):
        mujoco.mj_step(scene.model, d)
        q = d.qpos[ix.qpos_adr[0] + 3 : ix.qpos_adr[0] + 7]
        worst_tilt = max(worst_tilt, 2 * math.asin(min(1.0, math.hypot(q[1], q[2]))))
    assert worst_tilt < math.radians(2.0)
    assert ix.twists(d)[0, 0] == pytest.approx(-ix.geometry.max_speed, rel=0.03)
    assert _no_warnings(d)


def test_rangefinder_facing_a_box_reads_its_distance_within_1_cm() -> None:
    box = {"kind": "box", "name": "target", "min": [13.0, 4.0], "max": [14.0, 16.0], "height": 2.0}
    scene = build_scene(_bare(obstacles=[box]))
    ix, d = scene.index, scene.make_data()
    radius = ix.geometry.radius
    angles = ix.ray_angle
    front = ix.ray_sector == 1
    # rays start on the chassis rim; each front ray meets the face x = 13 after this distance
    expected = (13.0 - 10.0 - radius * np.cos(angles[front])) / np.cos(angles[front])
    got = ix.ray_distances(d)[0, front]
    np.testing.assert_allclose(got, expected, atol=0.01)
    straight = np.flatnonzero(np.isclose(angles, 0.0))
    assert len(straight) == 1 and abs(ix.ray_distances(d)[0, straight[0]] - (3.0 - radius)) < 0.01
    origins, dirs = ix.ray_frames(d)
    hit = origins[0, front] + got[:, None] * dirs[0, front]
    np.testing.assert_allclose(hit[:, 0], 13.0, atol=0.01)
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=-1), 1.0)


def test_a_ray_that_hits_nothing_reads_minus_one_and_means_nothing_within_range() -> None:
    far = {"kind": "box", "name": "far", "min": [17.0, 8.0], "max": [18.0, 12.0], "height": 2.0}
    scene = build_scene(_bare(obstacles=[far]))
    ix, d = scene.index, scene.make_data()
    raw = d.sensordata[ix.ray_rows[0]]
    centre = np.isclose(ix.ray_angle, 0.0)
    assert raw[centre][0] == pytest.approx(7.0 - ix.geometry.radius, abs=0.01)  # a real hit, beyond range
    assert (raw[~centre & (np.abs(ix.ray_angle) > 0.6)] == -1.0).all()  # misses everything: MuJoCo's -1
    readings = ix.ray_distances(d)[0]
    assert (readings == NO_HIT).all()  # both are "nothing within the 5 m range"


def test_rays_never_see_the_robots_own_wheels_or_the_floor() -> None:
    # a full circle of rays, alone in an empty world: any reading would be the robot itself
    scene = build_scene(_bare(robot={"sectors": 6, "sector_deg": 60, "rays_per_sector": 12}))
    ix, d = scene.index, scene.make_data()
    _drive(scene, d, np.array([[8.0, 3.0]]), 2.0)  # also while driving and turning
    assert ix.ray_rows.shape == (1, 72)
    assert (d.sensordata[ix.ray_rows] == -1.0).all()


def test_robot_block_parameters_are_applied_to_the_model() -> None:
    robot = {"radius": 0.5, "wheel_radius": 0.12, "track": 0.7, "mass": 65.0, "max_speed": 2.0,
             "rays_per_sector": 4, "sectors": 2, "sector_deg": 45, "ray_range": 8.0}
    scenario = _bare(robot)
    scene = build_scene(scenario)
    m, ix = scene.model, scene.index
    geo = robot_geometry(scenario.robot)
    assert mujoco.mj_getTotalmass(m) == pytest.approx(65.0)
    np.testing.assert_allclose(m.actuator_ctrlrange[ix.actuator[0]], [[-2.0 / 0.12, 2.0 / 0.12]] * 2)
    assert (m.actuator_forcerange[ix.actuator[0], 1] > 0).all()
    wheel_bodies = m.jnt_bodyid[ix.wheel_joint[0]]
    np.testing.assert_allclose(m.body_pos[wheel_bodies, 1], [0.35, -0.35])
    chassis = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "r/chassis")
    assert m.geom_size[chassis, 0] == pytest.approx(0.5)
    wheel_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "r/left_wheel")
    assert m.geom_size[wheel_geom, 0] == pytest.approx(0.12)
    layout = ray_layout(scenario.robot)
    assert ix.ray_rows.shape == (1, 8) and layout.n_sectors == 2
    np.testing.assert_allclose(np.degrees(ix.ray_angle), [-39.375, -28.125, -16.875, -5.625,
                                                          5.625, 16.875, 28.125, 39.375])
    assert ix.ray_range == 8.0 and geo.max_wheel_speed == pytest.approx(2.0 / 0.12)
    d = scene.make_data()
    assert d.qpos[ix.qpos_adr[0] + 2] == pytest.approx(0.12)  # axle at wheel height: wheels on the floor


def test_wheel_speed_inversion_round_trips() -> None:
    geo = robot_geometry(_bare().robot)
    v, w = np.array([1.0, 0.0, -0.4]), np.array([0.0, 2.0, 0.7])
    wheels = geo.wheel_speeds(v, w)
    back_v, back_w = geo.twist(wheels)
    np.testing.assert_allclose(back_v, v)
    np.testing.assert_allclose(back_w, w)
    np.testing.assert_allclose(wheels[0], [10.0, 10.0])


@pytest.mark.parametrize(
    "robot",
    [
        {"radius": 0.15, "wheel_radius": 0.1, "track": 0.2, "mass": 2.0},
        {"radius": 0.15, "wheel_radius": 0.03, "track": 3.0, "mass": 500.0},
        {"radius": 0.2, "wheel_radius": 0.15, "track": 0.25, "mass": 40.0},
        {"radius": 0.6, "wheel_radius": 0.3, "track": 0.8, "mass": 500.0},
        {"radius": 2.0, "wheel_radius": 0.5, "track": 3.0, "mass": 2000.0, "max_speed": 10.0},
    ],
    ids=["small-light", "tiny-wheels-wide", "big-wheels", "large-heavy", "largest"],
)
def test_robots_across_the_envelope_stay_upright_under_random_commands(robot: dict) -> None:
    scene = build_scene(_bare(robot, start=(30.0, 30.0), size=(60, 60)), timestep=MAX_TIMESTEP)
    m, d = scene.model, scene.make_data()
    rng = np.random.default_rng(3)
    lo, hi = m.actuator_ctrlrange.T
    worst = 0.0
    for i in range(round(3.0 / m.opt.timestep)):
        if i % 20 == 0:
            d.ctrl[:] = rng.uniform(lo, hi)
        mujoco.mj_step(m, d)
        q = d.qpos[3:7]
        worst = max(worst, 2 * math.asin(min(1.0, math.hypot(q[1], q[2]))))
    assert worst < math.radians(10.0) and _no_warnings(d)


@pytest.mark.parametrize(
    "robot, field",
    [({"radius": 0.1}, "robot.radius"), ({"track": 0.15}, "robot.track"),
     ({"radius": 0.2, "wheel_radius": 0.2}, "robot.wheel_radius")],
)
def test_robot_blocks_outside_the_tested_envelope_are_rejected(robot: dict, field: str) -> None:
    from epso.errors import ScenarioError

    with pytest.raises(ScenarioError, match=field):
        build_scene(_bare(robot))
