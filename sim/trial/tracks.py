"""What each robot tracks: the plan's (or explicit) paths and the planned numbers for the result."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from epso.errors import ParameterError
from epso.metrics import path_length, turn_points
from epso.scenario.model import Scenario


@dataclass(frozen=True)
class Tracks:
    """Per robot (scenario order): the path to track and the planned metrics; plus the plan."""

    paths: list[np.ndarray]
    planned_length: list[float]
    smoothed_length: list[float | None]
    turn_points_planned: list[int]
    plan_failed: list[bool]
    planner_parameters: dict[str, Any]
    planning_time_s: float
    plan: Any
    plan_dicts: list[dict[str, Any]] | None = None
    """Per robot, its plan-JSON dict (RobotPlan.to_dict); explicit paths: the path alone."""
    setup_time_s: float = 0.0
    """The plan's one-time map set-up (epso.planners.plan), apart from its planning time."""


def plan_tracks(
    scenario: Scenario, planner: str, seed: int, plan: Any, paths: Sequence[np.ndarray] | None,
    params: Mapping[str, Any],
) -> Tracks:
    """Plan (unless given a plan or paths) and extract the per-robot paths and planned metrics."""
    R = len(scenario.robots)
    if paths is not None:
        if len(paths) != R:
            raise ParameterError(f"paths: need one path per robot ({R}), got {len(paths)}")
        ps = [np.asarray(p, dtype=float).reshape(-1, 2) for p in paths]
        lengths = [path_length(p) for p in ps]
        given = [{"name": r.name, "explicit": True, "path": np.round(p, 6).tolist(),
                  "waypoints": np.round(p, 6).tolist(), "length_m": float(n)}
                 for r, p, n in zip(scenario.robots, ps, lengths, strict=True)]
        return Tracks(ps, lengths, [None] * R, [turn_points(p) for p in ps], [False] * R,
                      {"explicit_paths": True}, 0.0, None, given)
    if plan is None:
        from epso.planners import plan as make_plan

        plan = make_plan(scenario, planner, seed, **params)
    ps = [np.asarray(r.path, dtype=float) for r in plan.robots]
    smooths = plan.parameters.get("smoothing", "none") not in (None, "none", "polyline")
    return Tracks(
        ps,
        [path_length(r.waypoints) for r in plan.robots],
        [float(r.length_m) if smooths else None for r in plan.robots],
        [int(r.turn_points) for r in plan.robots],
        [not bool(r.reached_goal) for r in plan.robots],
        dict(plan.parameters),
        float(plan.planning_time_s),
        plan,
        [r.to_dict() for r in plan.robots],
        float(getattr(plan, "setup_time_s", 0.0)),
    )
