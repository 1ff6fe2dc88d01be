"""Planners: a registry of named planner classes and ``plan()``, which returns the plan JSON's values.

Owns: the registry (registry.py), the plan values and their metrics (result.py), the
per-map cache (mapcache.py), ``plan()`` and parameter resolution (api.py), and the
planners themselves, one module or package per family (pso/: mpso, epso, epso-safe and the swarm
they share; ompl_planners.py: the OMPL baselines).
May import: epso.* (scenario, occupancy, geodesic, pso, smoothing, metrics, params,
geometry); never mujoco, rerun or sim.

    from epso.planners import plan, planner_names
    p = plan("thesis-env1", "epso-safe", seed=0, swarm_size=40)   # keyword overrides
    p.robots[0].path, p.to_dict(), Plan.from_dict(d)
"""

from __future__ import annotations

import epso.planners.ompl_planners  # noqa: F401  (registers the planners)
import epso.planners.pso  # noqa: F401
from epso.planners.api import plan, resolve_params, validate_planner_block
from epso.planners.mapcache import MapCache, map_cache
from epso.planners.registry import (
    PLANNERS,
    Planner,
    PlannerOutput,
    get_planner,
    planner_names,
    planner_spec,
    register_planner,
)
from epso.planners.result import SCHEMA, Plan, RobotPlan, measure_robot

__all__ = [
    "PLANNERS", "SCHEMA", "MapCache", "Plan", "Planner", "PlannerOutput", "RobotPlan", "get_planner", "map_cache",
    "measure_robot", "plan", "planner_names", "planner_spec", "register_planner", "resolve_params",
    "validate_planner_block",
]  # fmt: skip
