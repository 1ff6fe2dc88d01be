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


LABEL_CONTRAST = 4.5
"""Least contrast ratio (WCAG 2 text) of a label's text against white: the viewer writes a label
in its point's colour on a pale box over the light grey floor, where yellow, lime or cyan text
could not be read (contrast 1.04-1.5)."""


def relative_luminance(rgb: np.ndarray) -> float:
    """WCAG 2 relative luminance of a 0-255 sRGB colour."""
    c = np.asarray(rgb, dtype=float) / 255.0
    c = np.where(c > 0.04045, ((c + 0.055) / 1.055) ** 2.4, c / 12.92)
    return float(c @ np.array([0.2126, 0.7152, 0.0722]))


def contrast_ratio(a: np.ndarray, b: np.ndarray) -> float:
    """WCAG 2 contrast ratio (1..21) of two colours."""
    la, lb = sorted((relative_luminance(a), relative_luminance(b)))
    return (lb + 0.05) / (la + 0.05)


def label_color(index: int) -> np.ndarray:
    """The robot's colour darkened (its hue kept) until its text reads on white: its label's colour."""
    c = robot_color(index).astype(float)
    for k in range(21):
        shade = np.round(c * (1.0 - 0.05 * k)).astype(np.uint8)
        if contrast_ratio(shade, np.array([255, 255, 255])) >= LABEL_CONTRAST:
            return shade
    return np.zeros(3, dtype=np.uint8)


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


CHART_H = 1.0
"""Height of a convergence chart's box, in its 2D view's units (a 2D view keeps x and y to one scale)."""


def chart_width(n_robots: int) -> float:
    """Width of a convergence chart's box: the charts stack one per robot in a column, so with
    more robots each view is flatter and the box is made as flat (about the view's shape)."""
    return CHART_H * max(4.0, 0.8 * n_robots)
