"""How a recording looks: each robot's colours (from ``epso.palette``) and the sizes of marks.

Sizes that must stay visible whatever the map's scale (robot markers, goals, trails, paths,
rays) are in UI points (``rr.Radius.ui_points``): a 100 m map otherwise draws a 0.35 m robot
as a 4-pixel dot. Trails are a pale tint of the robot's colour, so the driven track and the
tracked path (full colour) are told apart; planned waypoints are a dark shade.
"""

from __future__ import annotations

import numpy as np
import rerun as rr

from epso.palette import FLOOR_RGB, SHELF_RGB, WALL_RGB, robot_rgb

FLOOR_COLOR = FLOOR_RGB[0]
SHELF_COLOR = SHELF_RGB
WALL_COLOR = WALL_RGB

MARKER_PT = 7.0
"""Radius of the dot that marks each robot's pose, in UI points."""
GOAL_PT = 5.0
TRAIL_PT = 2.5
PATH_PT = 1.2
PLANNED_PT = 0.8
RAY_PT = 0.9
TRAIL_TINT = 0.55
"""Fraction of white mixed into a robot's colour for its trail."""


def ui(points: float) -> np.ndarray:
    """A radius in UI points (rerun stores them as negative scene radii)."""
    return np.atleast_1d(np.asarray(rr.Radius.ui_points(points), dtype=np.float32))


def robot_color(index: int) -> np.ndarray:
    """RGB (uint8) of robot ``index``: its marker, body, goal, path and metric series."""
    return np.array(robot_rgb(index), dtype=np.uint8)


def trail_color(index: int) -> np.ndarray:
    """The robot's colour mixed with white: where it drove, distinct from its path."""
    c = robot_color(index).astype(float)
    return np.round(c + TRAIL_TINT * (255.0 - c)).astype(np.uint8)


def planned_color(index: int) -> np.ndarray:
    """A dark shade of the robot's colour for the planner's waypoint polyline."""
    return robot_color(index) // 2


def ray_color(index: int) -> np.ndarray:
    """Rays: the robot's colour, a little lighter so they read over its path."""
    return np.minimum(robot_color(index).astype(int) + 60, 255).astype(np.uint8)
