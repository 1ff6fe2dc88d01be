"""``plan(scenario, planner, seed, **params)``: resolve the config, set up, solve, time both, return a Plan.

``planning_time_s`` is the planner's own work (``solve``); the one-time map set-up that the first
plan on a map in a process pays (``Planner.prepare_map``: grids, distance fields, cached afterwards) is
``setup_time_s``, so a planner's planning time does not depend on what ran before it.

Parameters in force: the planner's ``default_config()`` < the scenario's ``planner:`` block
(keys of other planners are skipped, keys of no planner are errors) < the caller's overrides.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from epso.errors import ParameterError, ScenarioError
from epso.params import flat_fields, with_overrides
from epso.planners.registry import PLANNERS, get_planner
from epso.planners.result import Plan
from epso.scenario.model import Scenario, load_scenario


def resolve_params(scenario: Scenario, planner: str, overrides: Mapping[str, Any] | None = None) -> Any:
    """The config ``planner`` runs with on ``scenario`` given ``overrides`` (validated, frozen)."""
    cls = get_planner(planner)
    validate_planner_block(scenario)
    config = with_overrides(cls.default_config(), scenario.planner, "planner.", skip_unknown=True)
    return with_overrides(config, overrides or {})


def validate_planner_block(scenario: Scenario) -> None:
    """Check a scenario's ``planner:`` block: each key must belong to some registered planner, with a
    value valid for every planner that has it. ScenarioError ``<file>: planner.<key>: ...`` otherwise."""
    if not scenario.planner:  # nothing to check: no planner module need load (a fresh trial's start-up)
        return
    where = str(scenario.source) if scenario.source is not None else scenario.name
    leaves = {name: flat_fields(cls.default_config()) for name, cls in PLANNERS.items()}
    for key, value in scenario.planner.items():
        owners = [name for name, fs in leaves.items() if key in fs]
        try:
            if not owners:
                known = sorted({k for fs in leaves.values() for k in fs})
                raise ParameterError(f"planner.{key}: unknown parameter (got {value!r}; known: "
                                     f"{', '.join(known)})")
            for name in owners:
                with_overrides(PLANNERS.get(name).default_config(), {key: value}, "planner.")
        except ParameterError as exc:
            raise ScenarioError(f"{where}: {exc}") from None


def plan(scenario: Scenario | str | Path, planner: str, seed: int, **params: Any) -> Plan:
    """Plan every robot of ``scenario`` with the registered ``planner`` and ``seed``.

    ``params`` override config fields by name; unknown names or bad values raise
    ParameterError naming the parameter.
    """
    s = load_scenario(scenario)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed: must be a non-negative integer (got {seed!r})")
    config = resolve_params(s, planner, params)
    solver = get_planner(planner)(config)
    t0 = time.perf_counter()
    solver.prepare_map(s)
    t1 = time.perf_counter()
    out = solver.solve(s, int(seed))
    return Plan(s.name, planner, int(seed), time.perf_counter() - t1, solver.parameters(), out.robots,
                out.evaluations, t1 - t0)
