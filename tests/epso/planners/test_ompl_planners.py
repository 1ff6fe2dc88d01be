"""OMPL baselines: every one plans the thesis maps collision-free to every goal, deterministically
per seed, on the same plan contract; bit-star drives under MuJoCo without a contact."""

from __future__ import annotations

import json

import numpy as np
import pytest

from epso.planners import PLANNERS, plan
from epso.scenario import load_scenario
from sim.cli import main

BASELINES = ("rrt-connect", "bit-star", "rrt-star", "prm-star")
SLOW = {"rrt-star", "prm-star"}
ENVS = ("thesis-env1", "thesis-env2", "thesis-env3")


def _marks(name: str) -> list:
    return [pytest.mark.slow] if name in SLOW else []


@pytest.mark.parametrize("planner", [pytest.param(n, marks=_marks(n)) for n in BASELINES])
def test_baseline_plans_every_thesis_map_free_to_every_goal(planner):
    for env in ENVS:
        s = load_scenario(env)
        p = plan(s, planner, 0)
        for r, spec in zip(p.robots, s.robots, strict=True):
            assert r.reached_goal and r.collision_free, f"{env} {planner}: {r.name}"
            np.testing.assert_allclose(r.path[[0, -1]], [spec.start, spec.goal], atol=1e-6)
            assert r.min_clearance_m > s.robot.radius + 0.15  # the 0.2 m inflation margin, less the raster
            straight = float(np.linalg.norm(np.subtract(spec.goal, spec.start)))
            assert straight - 1e-6 <= r.length_m <= 1.2 * straight
        assert p.parameters["iterations"] > 0 and "clearance_margin_m" in p.parameters


@pytest.mark.parametrize("planner", [pytest.param(n, marks=_marks(n)) for n in BASELINES])
def test_same_seed_same_plan_and_the_plan_contract(planner):
    a, b = plan("thesis-env2", planner, 3), plan("thesis-env2", planner, 3)
    da, db = a.to_dict(), b.to_dict()
    for d in (da, db):
        d.pop("planning_time_s"), d.pop("setup_time_s")
    assert da == db
    for r in da["robots"]:
        assert {"waypoints", "path", "length_m", "turn_points", "turn_points_resampled", "max_curvature_1pm"} <= set(r)


def test_seeds_give_different_trees_and_budget_is_validated():
    a = plan("thesis-env1", "rrt-connect", 0).robots[0].path
    b = plan("thesis-env1", "rrt-connect", 5).robots[0].path
    assert a.shape != b.shape or not np.allclose(a, b)
    with pytest.raises(Exception, match="iterations"):
        plan("thesis-env1", "bit-star", 0, iterations=0)
    assert {"rrt-star", "bit-star", "prm-star", "rrt-connect"} <= set(PLANNERS)


@pytest.mark.slow
def test_bit_star_trial_under_mujoco_has_no_contacts(tmp_path, capsys):
    out = tmp_path / "bit"
    assert main(["trial", "thesis-env1", "--planner", "bit-star", "--seed", "0", "--out", str(out)]) == 0
    result = json.loads((out / "result.json").read_text())
    assert result["status"] == "success" and result["planner"] == "bit-star"
    for r in result["robots"]:
        assert r["reached"] and r["shelf_contacts"] == 0 and r["robot_contacts"] == 0
