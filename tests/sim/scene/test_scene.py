"""The generated scene matches its scenario: obstacles, walls, floor, robots, name map, MJCF export."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from epso.scenario import Box, builtin_scenarios, load_scenario, scenario_from_dict
from sim.scene import GEOM_FLOOR, GEOM_ROBOT, GEOM_SHELF, GEOM_WALL, build_scene

SCENARIOS = sorted(builtin_scenarios())
DROP_HEIGHT = 20.0


def _ray_down(model: mujoco.MjModel, data: mujoco.MjData, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Geom id and distance of a ray cast straight down from DROP_HEIGHT at each point."""
    geoms, dists = np.empty(len(xy), dtype=int), np.empty(len(xy))
    hit = np.zeros(1, dtype=np.int32)
    for i, (x, y) in enumerate(xy):
        dists[i] = mujoco.mj_ray(model, data, np.array([x, y, DROP_HEIGHT]), np.array([0.0, 0.0, -1.0]),
                                 None, 1, -1, hit)
        geoms[i] = hit[0]
    return geoms, dists


def _interior_points(obstacle, rng: np.random.Generator, n: int) -> np.ndarray:
    """Random points well inside an obstacle (5 cm from its edges)."""
    if isinstance(obstacle, Box):
        lo, hi = np.add(obstacle.min, 0.05), np.subtract(obstacle.max, 0.05)
        return rng.uniform(lo, hi, size=(n, 2))
    r = (obstacle.radius - 0.05) * np.sqrt(rng.uniform(size=n))
    a = rng.uniform(0, 2 * np.pi, size=n)
    return np.column_stack([obstacle.center[0] + r * np.cos(a), obstacle.center[1] + r * np.sin(a)])


def _contains(obstacle, pts: np.ndarray) -> np.ndarray:
    if isinstance(obstacle, Box):
        return ((pts >= obstacle.min) & (pts <= obstacle.max)).all(axis=1)
    return np.linalg.norm(pts - obstacle.center, axis=1) <= obstacle.radius


@pytest.mark.parametrize("name", SCENARIOS)
def test_rays_cast_down_inside_obstacles_hit_shelves_and_free_points_hit_the_floor(name: str) -> None:
    scene = build_scene(name)
    s, ix, m, d = scene.scenario, scene.index, scene.model, scene.make_data()
    rng = np.random.default_rng(0)
    everything = s.all_obstacles  # walls, then obstacles: the geoms below in the same order
    geom_of = np.concatenate([ix.wall_geoms, ix.shelf_geoms])
    heights = np.array([o.height for o in everything])
    for o in everything:
        pts = _interior_points(o, rng, 20)
        inside = np.column_stack([_contains(other, pts) for other in everything])  # (n, all)
        top = np.where(inside, heights, -np.inf).max(axis=1)
        geoms, dists = _ray_down(m, d, pts)
        # the ray meets the top of the tallest primitive there, and that geom is one of those containing the point
        np.testing.assert_allclose(dists, DROP_HEIGHT - top, atol=1e-6)
        for g, row in zip(geoms, inside, strict=True):
            assert g in geom_of[row], f"{o.name}: ray hit {m.geom(g).name}, which is not there in the scenario"
        if not getattr(o, "is_wall", False):
            under_walls = inside[:, : len(s.walls)].any(axis=1)
            assert (ix.geom_kind[geoms[~under_walls]] == GEOM_SHELF).all()
        assert (ix.geom_kind[geoms] != GEOM_FLOOR).all()
    # free points: 5 cm clear of every obstacle and 1 m clear of every robot
    pts = rng.uniform([0, 0], [s.world.width, s.world.height], size=(4000, 2))
    starts = np.array([r.start for r in s.robots])
    clear = (s.signed_distance(pts) > 0.05) & (np.linalg.norm(pts[:, None] - starts[None], axis=2) > 1.0).all(1)
    geoms, dists = _ray_down(m, d, pts[clear][:400])
    assert (geoms == ix.floor_geom).all()
    np.testing.assert_allclose(dists, DROP_HEIGHT, atol=1e-6)


@pytest.mark.parametrize("name", SCENARIOS)
def test_robots_start_at_their_start_facing_their_heading(name: str) -> None:
    scene = build_scene(name)
    s, ix, d = scene.scenario, scene.index, scene.make_data()
    poses = ix.poses(d)
    np.testing.assert_allclose(poses[:, :2], [r.start for r in s.robots], atol=1e-9)
    err = np.angle(np.exp(1j * (poses[:, 2] - [r.heading for r in s.robots])))
    np.testing.assert_allclose(err, 0.0, atol=1e-9)
    assert ix.robot_names == tuple(r.name for r in s.robots)
    for r, name_ in enumerate(ix.robot_names):
        assert scene.model.body(ix.body[r]).name == f"{name_}/base"


def test_default_heading_faces_the_goal() -> None:
    s = load_scenario("thesis-env1")
    scene = build_scene(s)
    yaw = scene.index.poses(scene.make_data())[0, 2]
    r = s.robots[0]
    assert yaw == pytest.approx(math.atan2(r.goal[1] - r.start[1], r.goal[0] - r.start[0]))


def test_name_map_covers_every_geom_and_sensor_once() -> None:
    scene = build_scene("thesis-env1")
    m, ix = scene.model, scene.index
    s = scene.scenario
    assert len(ix.shelf_geoms) == len(s.obstacles) and len(ix.wall_geoms) == 4
    for i, o in enumerate(s.obstacles):
        assert m.geom(ix.shelf_geoms[i]).name == o.name
    owned = np.concatenate(ix.robot_geoms)
    assert len(owned) == len(set(owned.tolist()))
    assert set(owned.tolist()) == set(np.flatnonzero(ix.geom_kind == GEOM_ROBOT).tolist())
    assert {int(k) for k in np.unique(ix.geom_kind)} == {GEOM_FLOOR, GEOM_WALL, GEOM_SHELF, GEOM_ROBOT}
    assert ix.ray_rows.shape == (3, 15) and ix.ray_site.shape == (3, 15)
    assert sorted(ix.ray_rows.ravel().tolist()) == list(range(m.nsensordata))  # every row, once
    for r, name in enumerate(ix.robot_names):
        assert all(m.sensor(k).name.startswith(f"{name}/") for k in ix.ray_rows[r])
        assert all(m.site(k).name.startswith(f"{name}/") for k in ix.ray_site[r])
        assert all(m.actuator(a).name.startswith(f"{name}/") for a in ix.actuator[r])
        assert (ix.geom_robot[ix.robot_geoms[r]] == r).all()
    np.testing.assert_array_equal(np.bincount(ix.ray_sector), [5, 5, 5])
    assert np.degrees(ix.ray_angle.min()) == pytest.approx(-84.0)
    assert np.degrees(ix.ray_angle.max()) == pytest.approx(84.0)


def test_without_rays_the_scene_has_no_sensors() -> None:
    scene = build_scene("thesis-env1", with_rays=False)
    assert scene.model.nsensor == 0 and scene.index.ray_rows.shape == (3, 0)
    assert scene.index.ray_distances(scene.make_data()).shape == (3, 0)


def test_a_robot_driven_into_a_shelf_makes_contacts_the_index_classifies() -> None:
    s = scenario_from_dict({
        "name": "bump", "world": {"width": 20, "height": 20},
        "obstacles": [{"kind": "box", "name": "rack", "min": [8.0, 5.0], "max": [9.0, 15.0]}],
        "robots": [{"name": "a", "start": [6.0, 10.0], "goal": [12, 10]},
                   {"name": "b", "start": [3.0, 3.0], "goal": [3, 17]}],
    })
    scene = build_scene(s)
    m, d, ix = scene.model, scene.make_data(), scene.index
    ix.set_wheel_speeds(d, ix.geometry.wheel_speeds(np.array([1.0, 0.0]), np.array([0.0, 0.0])))
    touched = set()
    for _ in range(round(3.0 / m.opt.timestep)):
        mujoco.mj_step(m, d)
        g = d.contact.geom[: d.ncon]
        shelf_hits = (ix.geom_kind[g] == GEOM_SHELF).any(axis=1)
        robots = ix.geom_robot[g].max(axis=1)
        touched.update(robots[shelf_hits].tolist())
    assert touched == {0}  # robot a touched the rack, robot b only the floor
    assert ix.poses(d)[0, 0] < 8.0 - ix.geometry.radius + 0.02  # and did not pass through it


def test_timestep_outside_the_stable_range_is_an_input_error() -> None:
    from epso.errors import InputError

    with pytest.raises(InputError, match="timestep"):
        build_scene("thesis-env1", timestep=0.02)


@pytest.mark.parametrize("name", SCENARIOS)
def test_exported_mjcf_loads_in_stock_mujoco_and_simulates_the_same(name: str, tmp_path) -> None:
    scene = build_scene(name)
    path = tmp_path / "scene.xml"
    path.write_text(scene.to_xml())
    stock = mujoco.MjModel.from_xml_path(str(path))
    m = scene.model
    for attr in ("nbody", "ngeom", "njnt", "nu", "nsensor", "ncam", "nlight"):
        assert getattr(stock, attr) == getattr(m, attr), attr
    np.testing.assert_allclose(stock.geom_size, m.geom_size, atol=1e-6)
    np.testing.assert_allclose(stock.geom_pos, m.geom_pos, atol=1e-6)
    np.testing.assert_allclose(stock.qpos0, m.qpos0, atol=1e-6)  # MJCF keeps 6 digits
    np.testing.assert_allclose(stock.body_mass, m.body_mass, rtol=1e-6)
    a, b = mujoco.MjData(m), mujoco.MjData(stock)
    ctrl = np.random.default_rng(1).uniform(*m.actuator_ctrlrange.T)
    a.ctrl[:] = b.ctrl[:] = ctrl
    for _ in range(250):
        mujoco.mj_step(m, a)
        mujoco.mj_step(stock, b)
    # 6-digit orientations in MJCF shift the first contact solve slightly: agree to the millimetre
    np.testing.assert_allclose(a.qpos, b.qpos, atol=2e-3)
    ix = scene.index  # the same name map reads the stock model's data
    np.testing.assert_allclose(ix.ray_distances(a), ix.ray_distances(b), atol=1e-2)


def test_cli_scene_writes_mjcf_that_stock_mujoco_loads(tmp_path, capsys) -> None:
    from sim.cli import main

    out = tmp_path / "scene.xml"
    assert main(["scene", "thesis-env2", "-o", str(out)]) == 0
    assert "python -m mujoco.viewer --mjcf" in capsys.readouterr().out
    stock = mujoco.MjModel.from_xml_path(str(out))
    assert stock.nsensor == 3 * 15 and stock.nu == 6
    assert main(["scene", "thesis-env2", "-o", str(out), "--no-rays", "--timestep", "0.004"]) == 0
    stock = mujoco.MjModel.from_xml_path(str(out))
    assert stock.nsensor == 0 and stock.opt.timestep == 0.004
    assert main(["scene", "thesis-env2", "-o", str(out), "--timestep", "0.05"]) == 2
    assert main(["scene", "no-such-map", "-o", str(out)]) == 2


def test_awkward_obstacle_names_still_give_one_shelf_geom_each() -> None:
    s = scenario_from_dict({
        "name": "names", "world": {"width": 20, "height": 20},
        "obstacles": [{"kind": "box", "name": "robot1/base", "min": [8, 5], "max": [9, 6]},
                      {"kind": "box", "name": "robot1/base", "min": [8, 8], "max": [9, 9]},
                      {"kind": "circle", "name": "floor", "center": [15, 15], "radius": 1}],
        "robots": [{"name": "robot1", "start": [3, 3], "goal": [17, 3]}],
    })
    scene = build_scene(s)
    ix = scene.index
    assert [scene.model.geom(g).name for g in ix.shelf_geoms] == ["robot1_base", "robot1_base-1", "floor-2"]
    assert (ix.geom_kind[ix.shelf_geoms] == GEOM_SHELF).all() and ix.geom_kind[ix.floor_geom] == GEOM_FLOOR
    assert scene.model.geom(ix.floor_geom).name == "floor"


def _can_pair(m: mujoco.MjModel, a: int, b: int) -> bool:
    """MuJoCo's contype/conaffinity rule for a geom pair."""
    return bool((m.geom_contype[a] & m.geom_conaffinity[b]) or (m.geom_contype[b] & m.geom_conaffinity[a]))


def test_collision_filtering_wheels_touch_the_floor_chassis_touches_obstacles_and_robots() -> None:
    scene = build_scene("thesis-env1")
    m, ix = scene.model, scene.index
    G = mujoco.mjtObj.mjOBJ_GEOM
    gid = {n: mujoco.mj_name2id(m, G, n) for s in ("robot1", "robot2") for n in
           (f"{s}/chassis", f"{s}/left_wheel", f"{s}/caster", f"{s}/rear_caster")}
    shelf, wall, floor = int(ix.shelf_geoms[0]), int(ix.wall_geoms[0]), ix.floor_geom
    for part in ("left_wheel", "caster", "rear_caster"):
        g = gid[f"robot1/{part}"]
        assert _can_pair(m, g, floor)
        assert not any(_can_pair(m, g, o) for o in (shelf, wall, gid["robot2/chassis"], gid["robot2/left_wheel"]))
    c = gid["robot1/chassis"]
    assert all(_can_pair(m, c, o) for o in (shelf, wall, floor, gid["robot2/chassis"]))
    assert not _can_pair(m, shelf, floor) and not _can_pair(m, shelf, wall)
    # every shelf and wall in its own static body: no robot overlaps one world-sized box
    assert (m.geom_bodyid[ix.shelf_geoms] > 0).all() and (m.geom_bodyid[ix.wall_geoms] > 0).all()
    assert len(set(m.geom_bodyid[ix.shelf_geoms].tolist())) == len(ix.shelf_geoms)
    assert (m.body_weldid[m.geom_bodyid[ix.shelf_geoms]] == 0).all()  # static: welded to the world
