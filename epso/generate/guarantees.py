"""What every generated scenario guarantees, checked on the finished Scenario (not hoped for).

* every start and goal keeps the robot radius plus ``margin`` from walls and obstacles (exact
  geometry);
* starts are at least 2 radii plus ``margin`` apart, and so are goals;
* every goal is reachable from its start for the robot inflated by radius plus ``margin`` on
  the occupancy grid (``epso.maps.reachability``).

A miss raises GenerationError, which ``generate`` answers by building again.
"""

from __future__ import annotations

import numpy as np

from epso.errors import GenerationError
from epso.maps.reachability import unreachable_robots
from epso.scenario.model import Scenario


def clearance_misses(s: Scenario, margin: float) -> list[str]:
    """'robot.start' / 'robot.goal' labels of points closer than radius + margin to an obstacle."""
    pts = np.array([p for r in s.robots for p in (r.start, r.goal)], dtype=float)
    clear = s.signed_distance(pts)
    labels = [f"{r.name}.{key}" for r in s.robots for key in ("start", "goal")]
    return [lab for lab, c in zip(labels, clear, strict=True) if c < s.robot.radius + margin - 1e-9]


def separation_misses(s: Scenario, margin: float) -> list[str]:
    """'a/b start' labels of robot pairs whose starts (or goals) are closer than 2 radii + margin."""
    need = 2 * s.robot.radius + margin - 1e-9
    out = []
    for key in ("start", "goal"):
        pts = np.array([getattr(r, key) for r in s.robots], dtype=float)
        d = np.linalg.norm(pts[:, None] - pts[None], axis=2)
        for i, j in zip(*np.nonzero(np.triu(d < need, k=1)), strict=True):
            out.append(f"{s.robots[i].name}/{s.robots[j].name} {key}")
    return out


def check_guarantees(s: Scenario, margin: float, where: str) -> None:
    """Raise GenerationError naming the first guarantee ``s`` misses."""
    if bad := clearance_misses(s, margin):
        raise GenerationError(f"{where}: {bad[0]}: closer than radius + margin to an obstacle")
    if bad := separation_misses(s, margin):
        raise GenerationError(f"{where}: {bad[0]}: closer than 2 radii + margin")
    if bad := unreachable_robots(s, margin):
        raise GenerationError(f"{where}: {bad[0]}: goal not reachable for the inflated robot")
