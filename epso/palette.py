"""The colours of every picture of a scenario: robots, shelves, walls and floor.

One home for them, so a robot has the same colour in the MuJoCo scene, the rerun
recordings, the snapshots, the videos and the matplotlib figures. It lives in ``epso``
(imports nothing) so planning figures can use it without importing ``sim``.
Colours are 0-255 RGB tuples; ``rgba01`` converts for MuJoCo, ``hex_color`` for matplotlib.
"""

from __future__ import annotations

ROBOT_RGB: tuple[tuple[int, int, int], ...] = (
    (31, 102, 217),  # blue
    (214, 38, 41),  # red
    (26, 158, 64),  # green
    (150, 80, 200),  # purple
    (23, 191, 207),  # cyan
    (227, 120, 194),  # pink
    (225, 215, 0),  # yellow
    (20, 40, 120),  # navy
    (140, 220, 60),  # lime
    (190, 20, 140),  # magenta
    (0, 120, 120),  # teal
    (120, 20, 30),  # maroon
    (250, 70, 120),  # rose
    (20, 90, 30),  # dark green
    (0, 0, 250),  # pure blue
    (140, 90, 10),  # ochre
)
"""Robot colours in scenario order: 16 before the first repeat, every pair at least 70 apart
(RGB distance) and none within 80 of the shelf, wall or floor colours; perceptually (CIEDE2000,
``tests/epso/test_palette.py``) every pair at least 15 apart, and on a small mark (lightness
weighted half) at least 11. Robots 13, 15 and 16 were light blue, violet and black: a lightness
step from robot 1's blue, robot 4's purple and robot 8's navy, they read as one robot."""

SHELF_RGB = (219, 140, 46)
"""Amber shelves and stations."""
WALL_RGB = (115, 120, 133)
"""Blue-grey boundary walls."""
FLOOR_RGB = ((204, 207, 209), (189, 191, 196))
"""The floor's two checker tiles (light greys); recordings use the first."""


def robot_rgb(index: int) -> tuple[int, int, int]:
    """RGB (0-255) of robot ``index`` in scenario order; cycles after ``len(ROBOT_RGB)`` robots."""
    return ROBOT_RGB[index % len(ROBOT_RGB)]


def rgba01(rgb: tuple[int, int, int], alpha: float = 1.0) -> tuple[float, float, float, float]:
    """A 0-255 RGB colour as MuJoCo's 0-1 RGBA."""
    return (rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0, float(alpha))


def hex_color(rgb: tuple[int, int, int]) -> str:
    """A 0-255 RGB colour as matplotlib's ``#rrggbb``."""
    return "#{:02x}{:02x}{:02x}".format(*rgb)

ACTOR_RGB = (230, 120, 30)
"""Vehicles and custom actors (sim.actors): orange, apart from shelves, walls and robots."""
PERSON_RGB = (200, 60, 140)
"""People (sim.actors): magenta."""
