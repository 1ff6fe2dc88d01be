"""Family ``thesis-pairs``: a thesis map (thesis-env1..3) with random start/goal pairs in free space.

The thesis fixes three robots per map, so its seeds are not replicates; this family keeps
the map and draws new tasks: starts and goals in the map's largest free region for the
inflated robot, each goal at least ``min_distance`` in a straight line from its start.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from epso.generate.placement import draft_scenario, free_candidates, place_pairs, robot_entries
from epso.generate.registry import register_family
from epso.params import param
from epso.scenario.dump import obstacle_to_dict
from epso.scenario.model import RobotConfig, load_scenario

THESIS_MAPS = ("thesis-env1", "thesis-env2", "thesis-env3")


@dataclass(frozen=True)
class ThesisPairsConfig:
    """Parameters of the thesis-pairs family."""

    map: str = param("thesis-env1", choices=THESIS_MAPS, help="which thesis map")
    robots: int = param(3, 1, 16, help="number of robots")
    min_distance: float = param(30.0, 0.0, 120.0, help="least straight-line start-goal distance (m)")
    margin: float = param(0.3, 0.0, 1.0, help="clearance beyond the robot radius at starts, goals and passages (m)")

    @classmethod
    def default_config(cls) -> ThesisPairsConfig:
        """The defaults: thesis-env1, 3 robots, 30 m apart."""
        return cls()


@lru_cache(maxsize=8)
def _map_candidates(map_name: str, clearance: float) -> np.ndarray:
    """Free candidate points of a thesis map (cached: the exact clearance check of ~10^5 points is slow)."""
    base = load_scenario(map_name)
    return free_candidates(draft_scenario(base.world, base.obstacles), clearance)


@register_family("thesis-pairs", "a thesis map with random start/goal pairs in free space", ThesisPairsConfig)
def build_thesis_pairs(config: ThesisPairsConfig, rng: np.random.Generator, name: str) -> dict[str, Any]:
    """The map's world and obstacles, with ``robots`` fresh pairs from its largest free region."""
    base = load_scenario(config.map)
    radius = RobotConfig().radius
    candidates = _map_candidates(config.map, radius + config.margin)
    pairs = place_pairs(rng, candidates, config.robots, 2 * radius + config.margin, config.min_distance,
                        f"thesis-pairs: robots/min_distance: {config.robots} pairs {config.min_distance:g} m apart")
    w = base.world
    return {
        "name": name,
        "world": {"width": w.width, "height": w.height, "walls": w.walls, "wall_thickness": w.wall_thickness},
        "obstacles": [obstacle_to_dict(o) for o in base.obstacles],
        "robots": robot_entries(pairs),
    }
