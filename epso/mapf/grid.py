"""The grid a MAPF plan lives on: blocked cells, the cell size, and cell <-> world coordinates.

MovingAI convention: a cell is (x, y) = (column, row), row 0 at the top of the map. World frame
(docs/design.md): cell (x, y) has its centre at ((x + 0.5)·s, (H − y − 0.5)·s). A scenario made
by ``epso-sim import movingai`` keeps its cell size in ``planner.grid_cell_m``; any other scenario
gets a grid of that size (1 m by default) whose cells are blocked where the robot, standing at the
centre, would come within ``margin`` of an obstacle. Pure numpy; no MuJoCo.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from epso.errors import InputError
from epso.scenario import Scenario

GRID_KEY = "grid_cell_m"
"""The scenario ``planner:`` key holding the MAPF grid's cell size (metres)."""
DEFAULT_CELL_M = 1.0

Cell = tuple[int, int]


@dataclass(frozen=True, eq=False)
class Grid:
    """Blocked cells (H, W) indexed [row y, column x], and the cell size in metres."""

    blocked: np.ndarray
    cell: float

    @property
    def height(self) -> int:
        return int(self.blocked.shape[0])

    @property
    def width(self) -> int:
        return int(self.blocked.shape[1])

    def inside(self, c: Cell) -> bool:
        """True when the cell is on the map."""
        return 0 <= c[0] < self.width and 0 <= c[1] < self.height

    def free(self, c: Cell) -> bool:
        """True when the cell is on the map and not blocked."""
        return self.inside(c) and not bool(self.blocked[c[1], c[0]])

    def centre(self, c: Cell) -> tuple[float, float]:
        """World coordinates (m) of the centre of cell (x, y)."""
        return ((c[0] + 0.5) * self.cell, (self.height - c[1] - 0.5) * self.cell)

    def centres(self, cells: np.ndarray) -> np.ndarray:
        """World centres (N, 2) of cells (N, 2) = (x, y)."""
        c = np.asarray(cells, dtype=float).reshape(-1, 2)
        return np.column_stack([(c[:, 0] + 0.5) * self.cell, (self.height - c[:, 1] - 0.5) * self.cell])

    def cell_of(self, point: tuple[float, float]) -> Cell:
        """The cell containing a world point."""
        x = int(np.floor(point[0] / self.cell))
        y = self.height - 1 - int(np.floor(point[1] / self.cell))
        return (x, y)


def grid_of(scenario: Scenario, margin: float = 0.05) -> Grid:
    """The scenario's MAPF grid: cell size from ``planner.grid_cell_m`` (default 1 m); a cell is
    blocked when the robot at its centre is within ``margin`` of an obstacle or a wall."""
    cell = float(scenario.planner.get(GRID_KEY, DEFAULT_CELL_M))
    if not cell > 0:
        raise InputError(f"{scenario.source or scenario.name}: planner.{GRID_KEY}: must be positive (got {cell})")
    W = int(np.floor(scenario.world.width / cell + 1e-9))
    H = int(np.floor(scenario.world.height / cell + 1e-9))
    xs = (np.arange(W) + 0.5) * cell
    ys = (H - np.arange(H) - 0.5) * cell
    pts = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    clear = np.full(len(pts), np.inf)
    if scenario.all_obstacles:
        step = max(1, 2_000_000 // max(1, len(scenario.all_obstacles)))  # bounded memory on big maps
        for a in range(0, len(pts), step):
            clear[a:a + step] = scenario.clearance(pts[a:a + step])
    return Grid((clear <= scenario.robot.radius + margin).reshape(H, W), cell)


__all__ = ["DEFAULT_CELL_M", "GRID_KEY", "Cell", "Grid", "grid_of"]
