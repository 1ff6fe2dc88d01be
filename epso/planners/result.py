"""The plan values: ``RobotPlan`` (one robot's path and metrics) and ``Plan`` (the plan JSON).

``measure_robot`` turns any planner's waypoints and path into a RobotPlan with the same
metrics for every planner (epso.metrics against the exact scenario geometry), so planners
are compared on one ruler. Old plan JSON (without ``turn_points_resampled``) still loads.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

import epso.metrics as metrics
from epso.errors import ParameterError
from epso.scenario.model import Scenario
from epso.versions import dependency_versions

SCHEMA = 1


@dataclass(frozen=True, eq=False)
class RobotPlan:
    """One robot's plan and its metrics (the ``robots[]`` entry of the plan JSON)."""

    name: str
    reached_goal: bool
    collision_free: bool
    waypoints: np.ndarray
    path: np.ndarray
    length_m: float
    turn_points: int
    min_clearance_m: float
    max_curvature_1pm: float
    aol_rad_per_m: float
    convergence: tuple[float, ...]
    turn_points_resampled: int = 0
    """Turn points after resampling the path every 1 m of arc (the thesis' rule, sampling-independent)."""
    timing: tuple[float, ...] | None = None
    """Arrival time (s) at each path point when a coordinator timed the plan; None otherwise."""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict in the contract's key order (``timing`` only when set)."""
        d = {
            "name": self.name,
            "reached_goal": bool(self.reached_goal),
            "collision_free": bool(self.collision_free),
            "waypoints": np.round(self.waypoints, 6).tolist(),
            "path": np.round(self.path, 6).tolist(),
            "length_m": float(self.length_m),
            "turn_points": int(self.turn_points),
            "turn_points_resampled": int(self.turn_points_resampled),
            "min_clearance_m": float(self.min_clearance_m),
            "max_curvature_1pm": float(self.max_curvature_1pm),
            "aol_rad_per_m": float(self.aol_rad_per_m),
            "convergence": [float(c) for c in self.convergence],
        }
        if self.timing is not None:
            d["timing"] = [float(t) for t in self.timing]
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> RobotPlan:
        """Inverse of ``to_dict``; a file from before ``turn_points_resampled`` gets it computed from the path."""
        path = np.asarray(d["path"], dtype=float).reshape(-1, 2)
        resampled = d.get("turn_points_resampled")
        return cls(
            name=str(d["name"]),
            reached_goal=bool(d["reached_goal"]),
            collision_free=bool(d["collision_free"]),
            waypoints=np.asarray(d["waypoints"], dtype=float).reshape(-1, 2),
            path=path,
            length_m=float(d["length_m"]),
            turn_points=int(d["turn_points"]),
            min_clearance_m=float(d["min_clearance_m"]),
            max_curvature_1pm=float(d["max_curvature_1pm"]),
            aol_rad_per_m=float(d["aol_rad_per_m"]),
            convergence=tuple(float(c) for c in d["convergence"]),
            turn_points_resampled=int(resampled) if resampled is not None else metrics.turn_points_resampled(path),
            timing=None if d.get("timing") is None else tuple(float(t) for t in d["timing"]),
        )


def measure_robot(
    scenario: Scenario,
    i: int,
    waypoints: np.ndarray,
    path: np.ndarray,
    params: metrics.MetricParams,
    convergence: Sequence[float] = (),
) -> RobotPlan:
    """Robot i's RobotPlan: metrics of ``path`` against the exact geometry (not the raster)."""
    r = scenario.robots[i]
    m = metrics.evaluate_path(
        path, scenario, scenario.robot.radius, r.goal, params.goal_tolerance_m, params.turn_threshold_deg,
        params.cusp_threshold_deg,
    )
    cap = float(max(scenario.world.width, scenario.world.height))  # no obstacle at all: keep JSON finite
    return RobotPlan(
        name=r.name,
        reached_goal=m.reached_goal,
        collision_free=m.collision_free,
        waypoints=waypoints,
        path=path,
        length_m=m.length_m,
        turn_points=m.turn_points,
        min_clearance_m=min(m.min_clearance_m, cap),
        max_curvature_1pm=m.max_curvature_1pm,
        aol_rad_per_m=m.aol_rad_per_m,
        convergence=tuple(float(c) for c in convergence),
        turn_points_resampled=m.turn_points_resampled,
    )


@dataclass(frozen=True, eq=False)
class Plan:
    """A planner's answer for a scenario and seed: what ``epso-sim plan --json`` prints."""

    scenario: str
    planner: str
    seed: int
    planning_time_s: float
    parameters: dict[str, Any]
    robots: tuple[RobotPlan, ...]
    evaluations: int = 0
    """Fitness evaluations the swarm made (not in the JSON; for benchmarks)."""
    setup_time_s: float = 0.0
    """One-time map set-up this plan paid (0 once the map is cached in the process); not in planning_time_s."""
    versions: dict[str, str] | None = None
    """Dependency versions the plan was made with (None: this process's, filled in by to_dict)."""

    @property
    def convergence_total(self) -> np.ndarray:
        """Sum over robots of the best fitness per waypoint step (the thesis' Figures 4.12/4.18)."""
        if not self.robots:
            return np.zeros(0)
        n = max(len(r.convergence) for r in self.robots)
        padded = [np.pad(r.convergence, (0, n - len(r.convergence)), mode="edge") if r.convergence else np.zeros(n)
                  for r in self.robots]
        return np.sum(padded, axis=0)

    @property
    def all_reached(self) -> bool:
        return all(r.reached_goal for r in self.robots)

    @property
    def all_collision_free(self) -> bool:
        return all(r.collision_free for r in self.robots)

    def robot(self, name: str) -> RobotPlan:
        """The plan of the robot called ``name``."""
        for r in self.robots:
            if r.name == name:
                return r
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        """The plan JSON of docs/design.md as a dict."""
        return {
            "schema": SCHEMA,
            "scenario": self.scenario,
            "planner": self.planner,
            "seed": int(self.seed),
            "planning_time_s": float(self.planning_time_s),
            "setup_time_s": float(self.setup_time_s),
            "parameters": dict(self.parameters),
            "robots": [r.to_dict() for r in self.robots],
            "versions": dict(self.versions) if self.versions is not None else dependency_versions(),
        }

    def to_json(self, indent: int | None = None) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Plan:
        """Read a plan back from its JSON dict (e.g. a saved ``plan --json``)."""
        if d.get("schema") != SCHEMA:
            raise ParameterError(f"plan.schema: expected {SCHEMA} (got {d.get('schema')!r})")
        return cls(
            scenario=str(d["scenario"]),
            planner=str(d["planner"]),
            seed=int(d["seed"]),
            planning_time_s=float(d["planning_time_s"]),
            parameters=dict(d["parameters"]),
            robots=tuple(RobotPlan.from_dict(r) for r in d["robots"]),
            setup_time_s=float(d.get("setup_time_s", 0.0)),
            versions=dict(d["versions"]) if "versions" in d else None,
        )
