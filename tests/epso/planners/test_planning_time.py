"""planning_time_s is the planner's own work: the one-time map set-up (grids, distance fields) is done
by ``Planner.prepare_map`` and timed apart as ``setup_time_s``, so no plan's solve builds a cache that the
next planner on the map would find ready (what made the first plan per map look 10x slower)."""

from __future__ import annotations

import pytest

from epso.planners import get_planner, plan, resolve_params
from epso.planners.mapcache import _cached, map_cache
from epso.scenario import load_scenario
from sim.trial import run_settings, run_trial


@pytest.mark.parametrize("planner", ["mpso", "epso", "epso-safe", "rrt-star"])
def test_solve_builds_no_map_set_up(planner: str) -> None:
    s = load_scenario("thesis-env2")
    config = resolve_params(s, planner, {"swarm_size": 20} if "pso" in planner else {"iterations": 200})
    solver = get_planner(planner)(config)
    _cached.cache_clear()
    solver.prepare_map(s)
    cache = map_cache(s, 0.1)  # the one raster every planner here uses (a hit: prepare_map built it)
    misses, spaces, fields = _cached.cache_info().misses, len(cache.spaces), len(cache.fields)
    solver.solve(s, 0)
    assert _cached.cache_info().misses == misses  # no new raster during the timed part
    assert (len(cache.spaces), len(cache.fields)) == (spaces, fields)  # nor free-space graphs, geodesic fields


def test_setup_time_is_reported_apart_in_plans_and_results() -> None:
    _cached.cache_clear()
    first = plan("thesis-env1", "mpso", 0)
    cache = map_cache(load_scenario("thesis-env1"), 0.1)
    built = (_cached.cache_info().misses, len(cache.spaces), len(cache.fields))
    again = plan("thesis-env1", "epso", 0)
    assert first.setup_time_s > 0 and first.to_dict()["setup_time_s"] == first.setup_time_s
    assert again.setup_time_s >= 0 and again.to_dict()["setup_time_s"] == again.setup_time_s
    # the second plan found the first's set-up ready (a count, not a comparison of two timings)
    assert (_cached.cache_info().misses, len(cache.spaces), len(cache.fields)) == built
    r = run_trial("thesis-env1", "mpso", 0, settings=run_settings(dynamics="kinematic", time_limit_s=1.0), plan=first)
    assert r.to_dict()["setup_time_s"] == first.setup_time_s
    assert r.to_dict()["planning_time_s"] == first.planning_time_s
