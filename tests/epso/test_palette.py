"""One palette: 16 robot colours before a repeat, apart from each other and from the map's
colours, and the same colour for a robot in the MuJoCo scene, the recordings and the figures."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from epso.palette import FLOOR_RGB, ROBOT_RGB, SHELF_RGB, WALL_RGB, hex_color, rgba01, robot_rgb
from epso.scenario import scenario_from_dict


def _dist(a, b) -> float:
    return float(np.linalg.norm(np.subtract(a, b, dtype=float)))


def test_sixteen_robots_get_sixteen_distinct_colours():
    colours = [robot_rgb(i) for i in range(16)]
    assert len(set(colours)) == 16
    assert robot_rgb(16) == robot_rgb(0)  # cycles only after 16
    assert min(_dist(a, b) for a, b in itertools.combinations(colours, 2)) >= 70


@pytest.mark.parametrize("background", [SHELF_RGB, WALL_RGB, *FLOOR_RGB])
def test_no_robot_colour_is_near_a_map_colour(background):
    assert min(_dist(c, background) for c in ROBOT_RGB) >= 80


def test_conversions():
    assert rgba01((255, 0, 51), 0.5) == (1.0, 0.0, 0.2, 0.5)
    assert hex_color((31, 102, 217)) == "#1f66d9"


def test_scene_chassis_and_recording_use_the_palette():
    """Robot 2 was red in the scene and orange in the recording: now both take the palette."""
    import mujoco

    from sim.recording.style import robot_color
    from sim.scene import build_scene

    robots = [{"name": f"r{i}", "start": [2.0 + 2.5 * i, 3.0], "goal": [2.0 + 2.5 * i, 17.0]} for i in range(16)]
    scenario = scenario_from_dict({"name": "sixteen", "world": {"width": 44, "height": 20}, "robots": robots})
    scene = build_scene(scenario, with_rays=False)
    for i in range(16):
        gid = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_GEOM, f"r{i}/chassis")
        np.testing.assert_allclose(scene.model.geom_rgba[gid], rgba01(robot_rgb(i)), atol=1e-6)
        assert tuple(robot_color(i)) == robot_rgb(i)
