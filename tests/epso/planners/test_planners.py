"""Planners on real maps: the U-shelf trap, determinism, parameters, the plan JSON and CLI,
and the thesis environments (env1-3, seeds 0-4) with the table of lengths and turn points."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from epso import metrics
from epso.errors import ParameterError, ScenarioError
from epso.planners import PLANNERS, Plan, map_cache, plan, resolve_params, validate_planner_block
from epso.planners.pso.config import SwarmParams, coefficient_schedule
from epso.scenario import load_scenario, scenario_from_dict
from sim.cli import main

U_TRAP = {
    "name": "u-trap",
    "description": "robot inside a U-shaped shelf whose open side faces away from the goal",
    "world": {"width": 50, "height": 36, "walls": True},
    "obstacles": [
        {"kind": "box", "name": "u-back", "min": [24, 6], "max": [25, 30]},
        {"kind": "box", "name": "u-low", "min": [10, 6], "max": [25, 7]},
        {"kind": "box", "name": "u-high", "min": [10, 29], "max": [25, 30]},
    ],
    "robots": [{"name": "trapped", "start": [22, 18], "goal": [40, 18]}],
}


@pytest.fixture(scope="module")
def trap():
    return scenario_from_dict(U_TRAP)


# --------------------------------------------------------------------------- trap scene


@pytest.mark.parametrize("greedy_planner", ["mpso", "mpso-tuned"])
def test_trap_mpso_reports_not_reached_and_epso_safe_escapes(trap, greedy_planner):
    for seed in (0, 1):
        greedy = plan(trap, greedy_planner, seed).robots[0]
        assert not greedy.reached_goal, "mpso must not claim the goal from inside the U"
        assert greedy.collision_free
        assert np.linalg.norm(greedy.waypoints[-1] - trap.robots[0].goal) > 10.0
        safe = plan(trap, "epso-safe", seed).robots[0]
        assert safe.reached_goal and safe.collision_free
        np.testing.assert_allclose(safe.path[-1], trap.robots[0].goal)
        # Around the arm: far longer than the 18 m straight line through the shelf.
        assert safe.length_m > 40.0
        assert metrics.min_clearance(safe.path, trap) >= trap.robot.radius + 0.3 - 0.06


def test_epso_safe_geodesic_field_sees_the_wall(trap):
    cache = map_cache(trap, 0.1)
    field = cache.field(trap.robot.radius + 0.35, 0.25, trap.robots[0].goal)
    start = np.array([trap.robots[0].start])
    euclid = float(np.linalg.norm(start - trap.robots[0].goal))
    assert field(start)[0] > 2 * euclid
    assert field(np.array([trap.robots[0].goal]))[0] == pytest.approx(0.0, abs=1e-9)


def _wall_scene(gap: float | None):
    """A wall across a 30 m room, with an opening of ``gap`` metres at y = 15 (None: closed)."""
    obstacles = [{"kind": "box", "min": [14, 0], "max": [16, 30]}]
    if gap is not None:
        obstacles = [
            {"kind": "box", "min": [14, 0], "max": [16, 15 - gap / 2]},
            {"kind": "box", "min": [14, 15 + gap / 2], "max": [16, 30]},
        ]
    return scenario_from_dict(
        {
            "name": "wall-gap",
            "world": {"width": 30, "height": 30},
            "obstacles": obstacles,
            "robots": [{"name": "r", "start": [5, 25], "goal": [25, 5]}],
        }
    )


@pytest.mark.parametrize("gap", [1.1, 1.6, 2.5])
def test_epso_safe_takes_a_gap_just_wider_than_the_robot(gap):
    """Robot diameter 0.7 m: a 1.1 m opening is tight (no room for the 0.3 m margin) but passable."""
    s = _wall_scene(gap)
    r = plan(s, "epso-safe", 0).robots[0]
    assert r.reached_goal and r.collision_free
    assert r.min_clearance_m > s.robot.radius
    assert r.min_clearance_m >= min(gap / 2, s.robot.radius + 0.3) - 0.15


def test_epso_safe_reports_an_unreachable_goal_honestly():
    r = plan(_wall_scene(None), "epso-safe", 0, max_waypoints=20).robots[0]
    assert not r.reached_goal and r.collision_free


# --------------------------------------------------------------------------- determinism


def _content(p: Plan) -> dict:
    d = p.to_dict()
    d.pop("planning_time_s"), d.pop("setup_time_s")  # timings: the only fields that may differ between runs
    return d


@pytest.mark.parametrize("planner", ["mpso", "epso", "mpso-tuned", "epso-safe"])
def test_same_seed_gives_identical_plan(planner):
    a = plan("thesis-env1", planner, 3)
    b = plan("thesis-env1", planner, 3)
    assert _content(a) == _content(b)


def test_different_seeds_draw_different_swarms():
    a = plan("thesis-env1", "mpso", 0).robots[0].waypoints
    b = plan("thesis-env1", "mpso", 1).robots[0].waypoints
    assert a.shape != b.shape or not np.array_equal(a, b)


def test_map_cache_is_shared_between_plans():
    s = load_scenario("thesis-env2")
    assert map_cache(s, 0.1) is map_cache(load_scenario("thesis-env2"), 0.1)


# --------------------------------------------------------------------------- parameters


def test_defaults_are_the_thesis_table_4_4():
    c = PLANNERS["epso"].default_config()
    p = c.swarm
    assert (p.swarm_size, p.max_waypoints, c.smoother.bezier_points, c.metrics.turn_threshold_deg) == (80, 30, 100, 5.0)
    assert (p.w_start, p.w_end, p.c1_start, p.c1_end, p.c2_start, p.c2_end) == (0.95, 0.4, 2.0, 0.5, 0.5, 2.0)
    assert (p.inner_iterations, p.schedule) == (1, "outer")  # one update per waypoint, schedules over K = 30
    sched = np.concatenate([coefficient_schedule(p, k) for k in range(1, p.max_waypoints + 1)])
    assert sched[-1] == pytest.approx([0.4, 0.5, 2.0])
    assert np.all(np.diff(sched[:, 0]) < 0) and np.all(np.diff(sched[:, 2]) > 0)
    tuned = PLANNERS["mpso-tuned"].default_config().swarm
    inner = coefficient_schedule(tuned, 7)
    assert len(inner) == 10 and inner[-1] == pytest.approx([0.4, 0.5, 2.0])
    const = coefficient_schedule(SwarmParams(constant_coefficients=True, w_start=1.2, c1_start=0.0, c2_start=2.0))
    assert np.all(const == [1.2, 0.0, 2.0])


def test_unknown_or_bad_parameters_name_the_parameter():
    with pytest.raises(ParameterError, match="warp_factor"):
        plan("thesis-env1", "mpso", 0, warp_factor=9)
    with pytest.raises(ParameterError, match="swarm_size"):
        plan("thesis-env1", "mpso", 0, swarm_size=0)
    with pytest.raises(ParameterError, match="smoothing"):
        plan("thesis-env1", "mpso", 0, smoothing="spline")
    with pytest.raises(ParameterError, match="planner"):
        plan("thesis-env1", "nope-star", 0)
    with pytest.raises(ParameterError, match="seed"):
        plan("thesis-env1", "mpso", -1)


def test_scenario_planner_block_overrides_and_is_validated():
    raw = {**U_TRAP, "name": "u-trap-small-swarm", "planner": {"swarm_size": 20, "inner_iterations": 4}}
    s = scenario_from_dict(raw)
    p = resolve_params(s, "epso-safe", {"inner_iterations": 6}).swarm
    assert (p.swarm_size, p.inner_iterations, p.geodesic) == (20, 6, True)
    assert plan(s, "mpso", 0).parameters["swarm_size"] == 20
    # The loader checks geometry only; the planners package checks the block when planning.
    typo = scenario_from_dict({**U_TRAP, "planner": {"swarm_sise": 20}})
    with pytest.raises(ScenarioError, match=r"^u-trap: planner\.swarm_sise: unknown parameter"):
        plan(typo, "mpso", 0)
    with pytest.raises(ScenarioError, match=r"planner\.goal_tolerance_m"):
        validate_planner_block(scenario_from_dict({**U_TRAP, "planner": {"goal_tolerance_m": -1.0}}))


# --------------------------------------------------------------------------- JSON and CLI

CONTRACT_TOP = ["schema", "scenario", "planner", "seed", "planning_time_s", "setup_time_s", "parameters", "robots",
                "versions"]
CONTRACT_ROBOT = [
    "name", "reached_goal", "collision_free", "waypoints", "path", "length_m", "turn_points", "turn_points_resampled",
    "min_clearance_m", "max_curvature_1pm", "aol_rad_per_m", "convergence",
]  # fmt: skip


def test_plan_json_follows_the_contract_and_round_trips():
    p = plan("thesis-env3", "epso", 0)
    d = json.loads(p.to_json())
    assert list(d) == CONTRACT_TOP and d["schema"] == 1
    for r, spec in zip(d["robots"], load_scenario("thesis-env3").robots, strict=True):
        assert list(r) == CONTRACT_ROBOT
        assert r["waypoints"][0] == list(spec.start)
        assert len(r["path"]) == 100  # epso: bezier_points samples
        assert len(r["convergence"]) >= len(r["waypoints"]) - 2
    back = Plan.from_dict(d)
    assert back.to_dict() == d


def test_convergence_falls_towards_the_goal():
    p = plan("thesis-env1", "mpso-tuned", 0)
    total = p.convergence_total
    starts = sum(np.linalg.norm(np.subtract(r.start, r.goal)) for r in load_scenario("thesis-env1").robots)
    assert total[0] < starts  # the first waypoint is already closer
    assert total[-1] < 0.1 * total[0]
    assert np.all(np.diff(total) <= 1e-6 + 5.0)  # no step makes things much worse


def test_cli_plan_json_plot_and_errors(tmp_path, capsys):
    out = tmp_path / "fig" / "env1.png"
    assert main(["plan", "thesis-env1", "--planner", "epso-safe", "--seed", "2", "--json", "--plot", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["planner"] == "epso-safe" and d["seed"] == 2 and len(d["robots"]) == 3
    with Image.open(out) as img:
        assert img.width > 1000 and img.height > 400
        colours = np.unique(np.asarray(img.convert("RGB")).reshape(-1, 3), axis=0)
        assert len(colours) > 20  # a drawn figure, not a blank canvas
    assert main(["plan", "thesis-env1", "--planner", "nope"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: planner:")
    assert main(["plan", "thesis-env1", "--planner", "mpso", "--param", "swarm_size=-3"]) == 2
    assert "swarm_size" in capsys.readouterr().err
    assert main(["plan", "thesis-env1", "--planner", "mpso", "--seed", "1", "--param", "swarm_size=40"]) == 0
    assert "robot1" in capsys.readouterr().out


# --------------------------------------------------------------------------- thesis environments

ENVS = ("thesis-env1", "thesis-env2", "thesis-env3")
SEEDS = range(5)
TABLE_PLANNERS = ("mpso", "epso", "epso-safe")


@pytest.fixture(scope="module")
def thesis_plans():
    return {(env, pl, seed): plan(env, pl, seed) for env in ENVS for pl in TABLE_PLANNERS for seed in SEEDS}


@pytest.mark.slow
def test_thesis_envs_mpso_and_epso_safe_are_free_and_reach(thesis_plans):
    """epso-safe always reaches; mpso's polyline is always free, and reaches every goal under the in-sample
    inverse-clearance reading; under the default reading (picked on unseen floors, docs/planners.md) env2's
    shelf-5 pocket catches some of robots 1-2 (89 % of mpso's thesis-map robots reach over seeds 0-4)."""
    from epso.planners.readings import reading_params

    reached = []
    for (env, pl, seed), p in thesis_plans.items():
        if pl == "epso":
            continue
        for r in p.robots:
            assert r.collision_free, f"{env} {pl} seed {seed}: {r.name} collides"
            if pl == "epso-safe":
                assert r.reached_goal, f"{env} {pl} seed {seed}: {r.name} did not reach its goal"
            else:
                reached.append(r.reached_goal)
    assert np.mean(reached) >= 0.8
    for env in ENVS:
        for seed in SEEDS:
            assert plan(env, "mpso", seed, **reading_params("inverse-clearance")).all_reached, (env, seed)


@pytest.mark.slow
def test_thesis_envs_table_and_invariants(thesis_plans):
    """Print mean length / turn points per robot per planner; check our own invariants."""
    lines = [f"{'env':<12} {'planner':<10} " + "  ".join(f"{n:>22}" for n in ("robot1", "robot2", "robot3"))]
    lines.append(f"{'':<12} {'':<10} " + "  ".join(f"{'length_m turns free%':>22}" for _ in range(3)))
    for env in ENVS:
        for pl in TABLE_PLANNERS:
            plans = [thesis_plans[(env, pl, s)] for s in SEEDS]
            cells = []
            for i in range(3):
                lengths = [p.robots[i].length_m for p in plans]
                turns = [p.robots[i].turn_points for p in plans]
                free = np.mean([p.robots[i].collision_free for p in plans]) * 100
                cells.append(f"{np.mean(lengths):8.2f} {np.mean(turns):5.1f} {free:5.0f}%")
            lines.append(f"{env:<12} {pl:<10} " + "  ".join(f"{c:>22}" for c in cells))
    print("\nmean over seeds 0-4 (length m, turn points, collision-free %)\n" + "\n".join(lines))
    scenarios = {env: load_scenario(env) for env in ENVS}
    for env in ENVS:
        for seed in SEEDS:
            m, e, s = (thesis_plans[(env, pl, seed)] for pl in TABLE_PLANNERS)
            for rm, re_, rs, spec in zip(m.robots, e.robots, s.robots, scenarios[env].robots, strict=True):
                straight = float(np.linalg.norm(np.subtract(spec.goal, spec.start)))
                # epso smooths exactly mpso's waypoints (same seed, same swarm).
                np.testing.assert_array_equal(re_.waypoints, rm.waypoints)
                assert re_.turn_points <= rm.turn_points
                assert re_.length_m <= rm.length_m + 1e-9  # a Bezier curve is inside the control polygon's hull
                for r in (rm, re_, rs):
                    if r.reached_goal:  # a plan parked in a pocket ends short, and says so
                        assert r.length_m >= straight - 0.5 - 1e-9  # tolerance: may end 0.5 m short
                np.testing.assert_allclose(rs.path[[0, -1]], [spec.start, spec.goal])
                assert rs.min_clearance_m > scenarios[env].robot.radius + 0.2


def test_swarm_segment_clearance_is_a_lower_bound_of_the_exact_one():
    """The swarm's fast lookup may be pessimistic, never optimistic: 'free' means free."""
    from epso.planners.pso.fitness import segment_clearance

    s = load_scenario("thesis-env2")
    grid = map_cache(s, 0.1).grid
    rng = np.random.default_rng(7)
    origins = rng.uniform(2, 98, (40, 2))
    ang = rng.uniform(0, 2 * np.pi, (40, 30))
    rad = 5.0 * np.sqrt(rng.uniform(0, 1, (40, 30)))
    points = origins[:, None] + rad[..., None] * np.stack([np.cos(ang), np.sin(ang)], -1)
    fast = segment_clearance(grid, origins, points, 5.0)
    t = np.linspace(0, 1, 400)
    seg = origins[:, None, None] + t[:, None] * (points[:, :, None] - origins[:, None, None])
    exact = s.signed_distance(seg.reshape(-1, 2)).reshape(seg.shape[:-1]).min(-1)
    assert np.all(fast <= exact + 1e-9)
    assert np.median(exact - fast) < 0.2  # and not uselessly pessimistic


def test_cli_validate_checks_the_planner_block(tmp_path, capsys):
    bad = tmp_path / "typo.yaml"
    bad.write_text(json.dumps({**U_TRAP, "planner": {"swarm_sise": 20}}))
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [err[0]] and err[0].startswith(f"error: {bad}: planner.swarm_sise: unknown parameter")
    good = tmp_path / "ok.yaml"
    good.write_text(json.dumps({**U_TRAP, "planner": {"swarm_size": 20}}))
    assert main(["validate", str(good)]) == 0
