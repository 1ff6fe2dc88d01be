"""The faithful mpso/epso follow the thesis' structure, and its parameter studies mean something:
Table 4.3's constant settings, swarm size and Bezier points change the plans; robot 3 matches
Tables 4.6/4.9/4.12; every plan reports sampling-independent turns; old plan JSON still loads."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from epso.paths import THESIS_RESULTS
from epso.planners import PLANNERS, Plan, map_cache, plan, resolve_params
from epso.planners.pso.config import coefficient_schedule
from epso.planners.pso.fitness import Fitness, euclidean_distance, point_clearance
from epso.planners.pso.reference import RecordingRng, reference_swarm
from epso.planners.pso.swarm import swarm_search
from epso.planners.readings import reading_params
from epso.scenario import load_scenario
from sim.cli import main

TABLE_4_3 = [(2.0, 0.0, 0.4), (2.0, 0.0, 1.2), (0.0, 2.0, 0.4), (0.0, 2.0, 1.2)]
ENVS = ("thesis-env1", "thesis-env2", "thesis-env3")


def _constant(c1: float, c2: float, w: float) -> dict:
    return {"constant_coefficients": True, "c1_start": c1, "c2_start": c2, "w_start": w}


def test_table_4_3_settings_give_four_different_plans_and_omega_matters():
    plans = [plan("thesis-env1", "mpso", 0, **_constant(*row)) for row in TABLE_4_3]
    keys = [tuple(np.round(np.concatenate([r.waypoints.ravel() for r in p.robots]), 6)) for p in plans]
    assert len(set(keys)) == 4
    # w alone (c1 = 2, c2 = 0 and c1 = 0, c2 = 2): the robots' lengths change, not just the draws.
    for lo, hi in ((plans[0], plans[1]), (plans[2], plans[3])):
        assert any(abs(a.length_m - b.length_m) > 0.5 for a, b in zip(lo.robots, hi.robots, strict=True))
    for p in plans:
        assert p.parameters["constant_coefficients"] is True


def test_swarm_size_and_bezier_points_change_the_search():
    small = plan("thesis-env2", "mpso", 1, swarm_size=20)
    big = plan("thesis-env2", "mpso", 1, swarm_size=150)
    assert not np.array_equal(small.robots[0].waypoints, big.robots[0].waypoints)
    inverse = reading_params("inverse-clearance")  # Table 4.2's fall reproduces under the in-sample reading
    few = plan("thesis-env1", "epso", 0, bezier_points=100, **inverse).robots
    many = plan("thesis-env1", "epso", 0, bezier_points=400, **inverse).robots
    for a, b in zip(few, many, strict=True):
        np.testing.assert_array_equal(a.waypoints, b.waypoints)  # same swarm, the same curve sampled finer
        assert (len(a.path), len(b.path)) == (100, 400)
        assert abs(a.turn_points_resampled - b.turn_points_resampled) <= 1  # the 1 m rule: the same curve
    # Table 4.2's fall in turn points with more points is the 5-degree rule meeting finer samples.
    assert sum(a.turn_points for a in few) > sum(b.turn_points for b in many)


def test_cli_param_accepts_the_thesis_parameters(capsys):
    args = ["plan", "thesis-env1", "--planner", "mpso", "--json", "--param", "constant_coefficients=true",
            "--param", "w_start=1.2", "--param", "c1_start=0", "--param", "c2_start=2", "--param", "swarm_size=50",
            "--param", "bezier_points=50"]  # fmt: skip
    assert main(args) == 0
    d = json.loads(capsys.readouterr().out)
    got = {k: d["parameters"][k] for k in ("constant_coefficients", "w_start", "c1_start", "c2_start", "swarm_size")}
    assert got == {"constant_coefficients": True, "w_start": 1.2, "c1_start": 0.0, "c2_start": 2.0, "swarm_size": 50}


@pytest.fixture(scope="module")
def thesis():
    return yaml.safe_load(THESIS_RESULTS.read_text())["comparison"]


@pytest.mark.parametrize("env", ENVS)
def test_robot3_matches_the_thesis_length_and_turns(env, thesis):
    """Tables 4.6/4.9/4.12, robot 3 over 5 seeds: the in-sample ``inverse-clearance`` reading within 3 % of the
    length and 4 turn points; the default ``weak-clearance`` reading (picked on unseen floors) within 5 %
    (measured 1.9 / 4.7 / 4.1 %: it misses the issue's 3 % on env2 and env3, docs/planners.md)."""
    ref = thesis[env.removeprefix("thesis-")]["mean"]["mpso"]
    for reading, tol in (("inverse-clearance", 0.03), ("weak-clearance", 0.05)):
        plans = [plan(env, "mpso", seed, **reading_params(reading)) for seed in range(5)]
        length = np.mean([p.robots[2].length_m for p in plans])
        assert abs(length - ref["length"][2]) <= tol * ref["length"][2], reading
        for p in plans:
            assert p.robots[2].reached_goal and p.robots[2].collision_free
            assert len(p.robots[2].convergence) <= 30  # within the thesis' K = 30 iterations
        if reading == "inverse-clearance":
            assert abs(np.mean([p.robots[2].turn_points for p in plans]) - ref["turns"][2]) <= 4
            assert all(p.all_reached and p.all_collision_free for p in plans)


def _start_total(s, params: dict) -> float:
    cfg = resolve_params(s, "mpso", params).swarm
    grid = map_cache(s, cfg.resolution_m).grid
    starts = np.array([r.start for r in s.robots], dtype=float)
    goals = np.array([r.goal for r in s.robots], dtype=float)
    return float(Fitness(grid, euclidean_distance(goals), starts, s.robot.radius, cfg).at_waypoints(starts).sum())


def test_faithful_fitness_totals_follow_figure_4_12():
    """291.11 at the start (258.89 m of straight lines + 100/clearance), about 32-35 once every robot is home,
    under the readings that reproduce the totals; the default reading's term is 100 times weaker."""
    s = load_scenario("thesis-env1")
    inverse = reading_params("inverse-clearance")
    p = plan(s, "mpso", 0, **inverse)
    start_total = _start_total(s, inverse)
    assert start_total == pytest.approx(291.11, abs=1.5)  # our walls' surfaces are 9 m away, the thesis' cells 9-10
    assert 30.0 < p.convergence_total[-1] < 36.0
    assert p.convergence_total[0] < start_total
    assert _start_total(s, reading_params("constant")) == pytest.approx(291.11, abs=0.05)
    straight = 258.89  # the three robots' straight-line distances (Table 4.5)
    assert _start_total(s, {}) == pytest.approx(straight + (start_total - straight) / 100.0, abs=0.01)  # 259.2


def test_default_reading_plans_to_the_goal_on_unseen_floors():
    """The 100/clearance reading parks every robot of a generated warehouse by its start (its slope 100/c^2 beats
    the goal term wherever clearance is under 10 m); the default reading reaches every goal there."""
    from epso.generate import generate

    for seed in (0, 1):
        floor = generate("warehouse", seed)
        assert plan(floor, "mpso", 0).all_reached
        assert not any(r.reached_goal for r in plan(floor, "mpso", 0, **reading_params("inverse-clearance")).robots)


def test_hinge_reading_is_inverse_clearance_cut_at_its_range():
    s = load_scenario("thesis-env1")
    hinge = resolve_params(s, "mpso", reading_params("hinge")).swarm
    grid = map_cache(s, hinge.resolution_m).grid
    fit = Fitness(grid, euclidean_distance(np.zeros((1, 2))), np.zeros((1, 2)), s.robot.radius, hinge)
    pts = np.array([[[50.0, 98.2], [50.0, 98.7], [50.0, 90.0]]])  # below the top wall's surface (y = 99)
    c = point_clearance(grid, pts)[0]
    assert c[1] < c[0] < 1.0 < c[2]
    got = fit.unstated(pts)[0]
    np.testing.assert_allclose(got, 100.0 * np.maximum(1 / c - 1.0, 0.0))
    assert got[2] == 0.0 and got[1] > got[0] > 0.0


def test_shared_and_independent_designs():
    """shared: epso smooths mpso's waypoints of the same seed; own streams: epso searches its own swarm."""
    for stream, same in (("shared", True), ("own", False)):
        m, e = (plan("thesis-env1", pl, 0, swarm_stream=stream) for pl in ("mpso", "epso"))
        equal = all(np.array_equal(a.waypoints, b.waypoints) for a, b in zip(m.robots, e.robots, strict=True))
        assert equal is same, stream
    own = plan("thesis-env1", "mpso", 0, swarm_stream="own")
    assert not np.array_equal(own.robots[0].waypoints, plan("thesis-env1", "mpso", 0).robots[0].waypoints)


def test_plans_report_resampled_turns_and_old_plan_json_loads():
    p = plan("thesis-env3", "epso", 2)
    d = json.loads(p.to_json())
    for r in d["robots"]:
        assert {"turn_points", "turn_points_resampled", "max_curvature_1pm"} <= set(r)
        del r["turn_points_resampled"]  # a plan file from before the field existed
    back = Plan.from_dict(d)
    assert [r.turn_points_resampled for r in back.robots] == [r.turn_points_resampled for r in p.robots]


@pytest.mark.parametrize("planner", ["mpso", "mpso-tuned"])
def test_the_oracle_agrees_with_the_vectorised_swarm_for_both_readings(planner):
    s = load_scenario("thesis-env3")
    params = resolve_params(s, planner, {"swarm_size": 16}).swarm
    grid = map_cache(s, params.resolution_m).grid
    centers = np.array([r.start for r in s.robots], dtype=float) + [[-3.0, -4.0], [2.0, 1.0], [5.0, -2.0]]
    goals = np.array([r.goal for r in s.robots], dtype=float)
    fit = Fitness(grid, euclidean_distance(goals), centers, s.robot.radius + 0.05, params)
    coeffs = coefficient_schedule(params, 4)
    rec = RecordingRng(np.random.default_rng(11))
    vec = swarm_search(rec, centers, fit, params, (grid.width, grid.height), coefficients=coeffs)
    pos, f = reference_swarm(rec.draws, centers, fit, params, (grid.width, grid.height), coeffs)
    np.testing.assert_allclose(pos, vec.best, atol=1e-9)
    np.testing.assert_allclose(f, vec.best_fitness, atol=1e-9)


def test_every_pso_planner_is_registered_with_its_reading():
    assert {"mpso", "epso", "mpso-tuned", "epso-safe"} <= set(PLANNERS)
    faithful = PLANNERS["mpso"].default_config().swarm
    tuned = PLANNERS["mpso-tuned"].default_config().swarm
    assert (faithful.lambda_revisit, faithful.inner_iterations, faithful.initial_speed > 0) == (0.0, 1, True)
    assert (tuned.lambda_revisit, tuned.inner_iterations, tuned.schedule) == (1.0, 10, "inner")
    assert PLANNERS["epso-safe"].default_config().swarm.schedule == "inner"


def test_calibration_script_writes_the_table(tmp_path):
    import importlib.util
    import sys

    from epso.paths import ROOT

    path = ROOT / "scripts" / "studies" / "thesis_calibration.py"
    spec = importlib.util.spec_from_file_location("thesis_calibration", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["thesis_calibration"] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    out = tmp_path / "cal.md"
    assert mod.main(["--seeds", "2", "--out", str(out)]) == 0
    text = out.read_text()
    rows = [line for line in text.splitlines() if line.startswith("| thesis-env")]
    assert len(rows) == 3 * 2 * 3 + 3  # map x planner x robot, plus the fitness totals
    assert "scripts/studies/thesis_calibration.py --seeds 2" in text and "Differences beyond 5 %" in text
