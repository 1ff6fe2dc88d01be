"""The result of a trial: per-robot and per-trial values, their JSON form, writing and reading.

``TrialResult.to_dict()`` is the result-JSON contract of docs/trials.md; ``write_result``
writes it atomically; ``load_result`` reads a result file back (also older ones).
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

SCHEMA = 1
STATUSES = ("success", "collision", "timeout", "stuck", "unstable", "plan_failed")


@dataclass(frozen=True)
class RobotResult:
    """One robot's entry in the result JSON."""

    name: str
    reached: bool
    time_to_goal_s: float | None
    planned_length_m: float
    smoothed_length_m: float | None
    executed_length_m: float
    turn_points_planned: int
    turn_points_executed: int
    tracking_error_rms_m: float
    tracking_error_max_m: float
    min_clearance_m: float
    min_robot_separation_m: float
    shelf_contacts: int
    robot_contacts: int
    energy_j: float
    final_position: tuple[float, float]

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["final_position"] = [float(self.final_position[0]), float(self.final_position[1])]
        return d


@dataclass(frozen=True, eq=False)
class TrialResult:
    """What happened in one trial; ``to_dict()`` is the result JSON of docs/trials.md."""

    scenario: str
    planner: str
    seed: int
    dynamics: str
    status: str
    planning_time_s: float
    wall_time_s: float
    sim_time_s: float
    sim_steps: int
    robots: tuple[RobotResult, ...]
    parameters: dict[str, Any]
    message: str = ""
    """One line on why the status is what it is (not in the JSON)."""
    trajectory: np.ndarray | None = field(default=None, repr=False)
    """(T, R, 2) positions per control tick (not in the JSON)."""
    loop_wall_s: float = 0.0
    """Wall time of the stepping loop alone, without planning and scene building (not in the JSON)."""
    loop_cpu_s: float = 0.0
    """CPU time of this process in the stepping loop (steadier than wall time on a busy machine)."""

    def to_dict(self) -> dict[str, Any]:
        return {
            "schema": SCHEMA,
            "scenario": self.scenario,
            "planner": self.planner,
            "seed": int(self.seed),
            "dynamics": self.dynamics,
            "status": self.status,
            "planning_time_s": float(self.planning_time_s),
            "wall_time_s": float(self.wall_time_s),
            "sim_time_s": float(self.sim_time_s),
            "sim_steps": int(self.sim_steps),
            "makespan_s": self.makespan_s,
            "sum_of_travel_s": self.sum_of_travel_s,
            "robots": [r.to_dict() for r in self.robots],
            "parameters": self.parameters,
        }

    @property
    def makespan_s(self) -> float | None:
        """The last robot's time to goal; None unless every robot reached its goal."""
        times = [r.time_to_goal_s for r in self.robots]
        return None if not times or None in times else float(max(times))

    @property
    def sum_of_travel_s(self) -> float | None:
        """The robots' times to goal summed (coordination's other cost); None unless all reached."""
        times = [r.time_to_goal_s for r in self.robots]
        return None if not times or None in times else round(float(sum(times)), 6)

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    def robot(self, name: str) -> RobotResult:
        for r in self.robots:
            if r.name == name:
                return r
        raise KeyError(name)


def write_result(result: TrialResult, path: Path | str) -> Path:
    """Write result.json atomically (temp file in the same folder, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".result-", suffix=".json", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(result.to_json())
            f.write("\n")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; results are for sharing
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
