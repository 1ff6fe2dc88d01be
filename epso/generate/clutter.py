"""Family ``clutter``: random boxes and circles at a target fill ratio, robots in the gaps.

Obstacles either overlap (clusters) or keep ``2 x (radius + margin)`` plus a little apart,
and keep that from the walls, so no slit narrower than the inflated robot appears; robots
are drawn from the largest free region, so every pair is reachable (and checked). The fill
ratio is the union of the obstacles over the floor inside the walls (on a 0.1 m raster); a
fill that cannot be reached is a clear error, not a looser floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from epso.errors import ParameterError
from epso.generate.placement import draft_scenario, free_candidates, mm, place_pairs, robot_entries
from epso.generate.registry import register_family
from epso.maps.reachability import blocked_cells
from epso.params import param
from epso.scenario.dump import obstacle_to_dict
from epso.scenario.model import Box, Circle, Obstacle, RobotConfig, World

WALL_M = 0.5
GAP_SLACK_M = 0.2
"""Spacing between obstacles beyond two inflated radii (the grid check needs a cell or two)."""
MAX_TRIES = 1500
"""Obstacle draws per floor before the fill is declared out of reach."""
FILL_GRID_M = 0.1
"""Raster on which the fill ratio (the union of the obstacles over the floor) is measured."""


@dataclass(frozen=True)
class ClutterConfig:
    """Parameters of the clutter family."""

    width: float = param(30.0, 5.0, 200.0, help="floor width (m)")
    height: float = param(20.0, 5.0, 200.0, help="floor height (m)")
    fill: float = param(0.15, 0.0, 0.4, help="obstacle area / floor area inside the walls")
    circle_fraction: float = param(0.4, 0.0, 1.0, help="share of obstacles that are circles")
    min_size: float = param(0.5, 0.2, 20.0, help="smallest obstacle side or diameter (m)")
    max_size: float = param(3.0, 0.2, 50.0, help="largest obstacle side or diameter (m)")
    robots: int = param(4, 1, 16, help="number of robots")
    min_distance: float = param(8.0, 0.0, 250.0, help="least straight-line start-goal distance (m)")
    margin: float = param(0.3, 0.0, 1.0, help="clearance beyond the robot radius at starts, goals and passages (m)")

    @classmethod
    def default_config(cls) -> ClutterConfig:
        """The defaults: 30 x 20 m, 15 % filled, 4 robots."""
        return cls()


@register_family("clutter", "random boxes and circles at a target fill ratio", ClutterConfig)
def build_clutter(config: ClutterConfig, rng: np.random.Generator, name: str) -> dict[str, Any]:
    """Obstacles until the fill is reached, then robot pairs in the free space between them."""
    if config.min_size > config.max_size:
        raise ParameterError(f"clutter: min_size: above max_size {config.max_size:g} (got {config.min_size:g})")
    radius = RobotConfig().radius
    gap = 2 * (radius + config.margin) + GAP_SLACK_M
    world = World(config.width, config.height, True, WALL_M)
    obstacles = _scatter(config, rng, gap)
    candidates = free_candidates(draft_scenario(world, obstacles), radius + config.margin)
    pairs = place_pairs(rng, candidates, config.robots, 2 * radius + config.margin, config.min_distance,
                        f"clutter: robots: {config.robots} pairs {config.min_distance:g} m apart at fill "
                        f"{config.fill:g}")
    return {
        "name": name,
        "world": {"width": config.width, "height": config.height, "walls": True, "wall_thickness": WALL_M},
        "obstacles": [obstacle_to_dict(o) for o in obstacles],
        "robots": robot_entries(pairs),
    }


def _scatter(config: ClutterConfig, rng: np.random.Generator, gap: float) -> list[Obstacle]:
    """Random obstacles until the fill is reached; each either overlaps others (a cluster) or keeps ``gap``
    from them, and keeps ``gap`` from the walls, so no slit narrower than the inflated robot appears."""
    lo = WALL_M + gap
    hi_x, hi_y = config.width - WALL_M - gap, config.height - WALL_M - gap
    bare = World(config.width, config.height, False, WALL_M)
    occupied = blocked_cells(bare, (), FILL_GRID_M, 0.0)
    floor_cells = occupied.size * (config.width - 2 * WALL_M) * (config.height - 2 * WALL_M) / (
        config.width * config.height)
    obstacles: list[Obstacle] = []
    for _ in range(MAX_TRIES):
        if occupied.sum() >= config.fill * floor_cells:
            return obstacles
        o = _random_obstacle(config, rng, len(obstacles) + 1, lo, hi_x, hi_y)
        if o is not None and all(g == 0.0 or g >= gap for g in (_gap(o, other) for other in obstacles)):
            obstacles.append(o)
            occupied |= blocked_cells(bare, (o,), FILL_GRID_M, 0.0)
    raise ParameterError(
        f"clutter: fill: reached {occupied.sum() / floor_cells:.2f} of {config.fill:g} in {MAX_TRIES} tries with "
        f"gaps of at least {gap:.2f} m (lower the fill, raise max_size, or enlarge the floor)"
    )


def _random_obstacle(config: ClutterConfig, rng: np.random.Generator, k: int, lo: float, hi_x: float,
                     hi_y: float) -> Obstacle | None:
    """A box or circle of random size whose extent lies within [lo, hi]; None when it cannot fit."""
    if rng.uniform() < config.circle_fraction:
        r = mm(rng.uniform(config.min_size, config.max_size) / 2)
        if hi_x - lo < 2 * r or hi_y - lo < 2 * r:
            return None
        return Circle(f"drum-{k}", (mm(rng.uniform(lo + r, hi_x - r)), mm(rng.uniform(lo + r, hi_y - r))), r, 1.5)
    w, h = (mm(v) for v in rng.uniform(config.min_size, config.max_size, 2))
    if hi_x - lo < w or hi_y - lo < h:
        return None
    x, y = mm(rng.uniform(lo, hi_x - w)), mm(rng.uniform(lo, hi_y - h))
    return Box(f"crate-{k}", (x, y), (mm(x + w), mm(y + h)), 1.5)


def _gap(a: Obstacle, b: Obstacle) -> float:
    """Distance between the surfaces of two obstacles (0 when they touch or overlap)."""
    if isinstance(a, Circle) and isinstance(b, Circle):
        return max(math.dist(a.center, b.center) - a.radius - b.radius, 0.0)
    if isinstance(a, Circle):
        a, b = b, a
    if isinstance(b, Circle):
        dx = max(a.min[0] - b.center[0], 0.0, b.center[0] - a.max[0])
        dy = max(a.min[1] - b.center[1], 0.0, b.center[1] - a.max[1])
        return max(math.hypot(dx, dy) - b.radius, 0.0)
    dx = max(a.min[0] - b.max[0], 0.0, b.min[0] - a.max[0])
    dy = max(a.min[1] - b.max[1], 0.0, b.min[1] - a.max[1])
    return math.hypot(dx, dy)

