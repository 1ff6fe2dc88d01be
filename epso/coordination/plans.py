"""Coordinate a planner's Plan: every robot's path becomes its timed trajectory (``path`` plus
``timing``, the time at each path point; a wait is a point repeated with a later time), and
the plan's ``parameters.coordination`` records how (order, methods, repairs, figures).

A robot re-routed (a detour or a space-time route) gets its plan metrics measured again on
the new path; a robot only timed keeps them (its geometry is the planner's, resampled).
"""

from __future__ import annotations

from dataclasses import asdict, replace
from typing import Any

import numpy as np

from epso.coordination.priority import Coordination, CoordinationParams, coordinate
from epso.metrics import MetricParams
from epso.planners import Plan, RobotPlan, measure_robot
from epso.scenario.model import Scenario


def coordinate_plan(
    scenario: Scenario, plan: Plan, *, priority: str = "scenario", params: CoordinationParams | None = None,
) -> tuple[Plan, Coordination]:
    """The plan with timing (robots that could not be coordinated keep timing None) and the outcome."""
    p = params or CoordinationParams()
    c = coordinate(scenario, [r.path for r in plan.robots], priority=priority, params=p)
    robots = tuple(_timed(scenario, i, r, c) for i, r in enumerate(plan.robots))
    parameters = dict(plan.parameters)
    parameters["coordination"] = summary(scenario, c, priority, p)
    return replace(plan, robots=robots, parameters=parameters), c


def _timed(scenario: Scenario, i: int, r: RobotPlan, c: Coordination) -> RobotPlan:
    """Robot i's RobotPlan following its trajectory (unchanged when it has none)."""
    tr = c.trajectories[i]
    if tr is None:
        return r
    timing = tuple(float(t) for t in np.round(tr.times, 4))
    if c.methods[i] in ("detour", "spacetime"):
        m = measure_robot(scenario, i, tr.points, tr.points, MetricParams(), r.convergence)
        return replace(m, timing=timing)
    return replace(r, path=tr.points, timing=timing)


def summary(scenario: Scenario, c: Coordination, priority: str, p: CoordinationParams) -> dict[str, Any]:
    """JSON-ready record of a coordination: settings, outcome, order, per-robot method, figures."""
    names = [r.name for r in scenario.robots]
    finite = float(max(scenario.world.width, scenario.world.height))  # JSON has no infinity
    return {
        "mode": "priority",
        "priority": priority,
        **asdict(p),
        "ok": bool(c.ok),
        "message": c.message,
        "order": [names[i] for i in c.order],
        "methods": dict(zip(names, c.methods, strict=True)),
        "conflict": list(c.conflict),
        "repairs": int(c.repairs),
        "planning_time_s": round(float(c.planning_time_s), 4),
        "separation_m": float(c.separation_m),
        "min_separation_m": round(min(float(c.min_separation_m), finite), 4),
        "makespan_s": round(float(c.makespan_s), 3),
        "sum_of_travel_s": round(float(c.sum_of_travel_s), 3),
    }
