"""Robots stay visible in every camera (issue 23 item 15), checked on real rendered pixels.

Top views draw each robot's disc above every path and goal ring in its palette colour; a follow
camera looks along the robot's heading and sees through the shelves in the way; its overlays are
thin and flat; a perspective view of a 100 m map marks every robot with a disc and a pin.
"""

from __future__ import annotations

import numpy as np
import pytest

from epso.palette import robot_rgb
from epso.scenario import load_scenario
from sim.scene import build_scene
from sim.scene.cameras import top_view_pixels
from sim.viz.occluders import obstacle_boxes, occluding
from sim.viz.renderer import render_image


def _near(img: np.ndarray, rgb, tol: float) -> np.ndarray:
    return np.linalg.norm(img.astype(float) - np.array(rgb, dtype=float), axis=-1) < tol


def _straight_paths(scenario) -> dict[str, np.ndarray]:
    return {r.name: np.array([r.start, r.goal], dtype=float) for r in scenario.robots}


def test_top_view_shows_each_robot_in_its_own_colour_above_other_robots_goals() -> None:
    """crossing-16: robot1 starts on robot9's goal; its disc showed robot9's lime ring."""
    s = load_scenario("crossing-16")
    img = render_image(s, width=400, paths=_straight_paths(s))
    pixels = top_view_pixels(s, np.array([r.start for r in s.robots]), 400, 400).round().astype(int)
    for i, (col, row) in enumerate(pixels):
        window = img[row - 1 : row + 2, col - 1 : col + 2].reshape(-1, 3).astype(float)
        err = np.linalg.norm(window - np.array(robot_rgb(i)), axis=1).max()
        assert err < 12, f"robot{i + 1}: {window.mean(axis=0).round()} at its start, not {robot_rgb(i)}"


def test_follow_camera_in_a_walled_corridor_shows_the_robot() -> None:
    """corridor-bay: 2 m shelves either side of a 1.5 m corridor; the camera saw only shelf tops."""
    s = load_scenario("corridor-bay")
    img = render_image(s, camera="follow:robot-a", width=320, height=240)
    centre = img[80:160, 100:220]  # the tracking camera looks at the robot
    blue = _near(centre, robot_rgb(0), 90).mean()
    assert blue > 0.08, f"robot-a covers {blue:.1%} of the image centre"


def test_follow_overlays_do_not_cover_the_followed_robot() -> None:
    """thesis-env1: the 0.4 m path tube and the 1.2 m goal disc swallowed the 0.35 m robot."""
    scene = build_scene(load_scenario("thesis-env1"), with_rays=False)
    paths = {"robot1": np.array([[90.0, 50.0], [60.0, 50.0], [10.0, 10.0]]),
             "robot2": np.array([[10.0, 50.0], [90.0, 50.5]])}  # fmt: skip  # robot2's path runs past robot1
    plain = render_image(scene, camera="follow:robot1", width=320, height=240, goals=True)
    marked = render_image(scene, camera="follow:robot1", width=320, height=240, paths=paths, goals=True)
    robot = _near(plain, robot_rgb(0), 90)
    robot[:, :100] = robot[:, 220:] = False
    assert robot.sum() > 400  # the chassis, seen from behind and above
    kept = (np.abs(marked.astype(int) - plain.astype(int)).sum(axis=-1) < 30)[robot].mean()
    assert kept > 0.9, f"only {kept:.0%} of the robot's pixels are left once paths are drawn"


def test_perspective_view_marks_every_robot() -> None:
    """thesis-env1 from above the south wall: each 0.35 m robot was a dot of a few pixels."""
    s = load_scenario("thesis-env1")
    img = render_image(s, camera="perspective", width=400, height=300)
    for i, r in enumerate(s.robots):
        count = int(_near(img, robot_rgb(i), 80).sum())
        assert count > 25, f"{r.name}: {count} pixels of its colour"


def test_occluding_finds_the_boxes_on_the_line_of_sight() -> None:
    boxes = np.array([[2.0, -1.0, 0.0, 3.0, 1.0, 2.0],   # on the line, tall enough
                      [2.0, -1.0, 0.0, 3.0, 1.0, 0.2],   # on the line, too low
                      [2.0, 5.0, 0.0, 3.0, 6.0, 2.0],    # beside it
                      [9.8, -0.5, 0.0, 10.5, 0.5, 2.0]])  # fmt: skip  # touching the robot itself
    eye, target = np.array([0.0, 0.0, 2.5]), np.array([[10.0, 0.0, 0.25]])
    assert occluding(boxes, eye, target).tolist() == [True, False, False, False]
    assert occluding(boxes, eye, np.array([[0.0, 0.0, 0.0]])).tolist() == [False] * 4  # straight down
    assert obstacle_boxes(load_scenario("corridor-bay")).shape == (8, 6)  # 4 walls, 4 shelves


@pytest.mark.parametrize("camera", ["follow:robot1", "perspective"])
def test_paths_and_goals_render_in_3d_views(camera: str) -> None:
    s = load_scenario("thesis-env1")
    img = render_image(s, camera=camera, width=160, height=120, paths=_straight_paths(s))
    assert img.shape == (120, 160, 3) and img.std() > 10
