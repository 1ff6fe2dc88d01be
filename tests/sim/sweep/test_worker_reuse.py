"""What a worker keeps between groups (the parsed floor, its scene, its optimal lengths) changes no result:
real trials of a sweep against the same trials run on a freshly loaded scenario with every cache cleared."""

from __future__ import annotations

import json
from dataclasses import asdict

from sweeputil import block, write_sweep

from epso.scenario.model import load_scenario
from sim.scene.cache import clear_scenes
from sim.sweep.expand import expand, group_trials
from sim.sweep.schema import load_sweep
from sim.sweep.worker import build_scenario, make_plan, parsed_scenario, run_group
from sim.trial import run_settings, run_trial
from sim.trial.standard_metrics import optimal_lengths

TIMINGS = ("wall_time_s", "planning_time_s", "setup_time_s")


def _same(d: dict) -> str:
    return json.dumps({k: v for k, v in d.items() if k not in TIMINGS})


def test_groups_of_one_floor_share_one_parsed_scenario_until_its_text_changes(tmp_path):
    path = write_sweep(tmp_path, block(seeds=2))
    a, b = (g[0] for g in group_trials(expand(load_sweep(path))))
    assert build_scenario(a) is build_scenario(b)
    (tmp_path / "tiny.yaml").write_text((tmp_path / "tiny.yaml").read_text().replace("max: [17, 13]", "max: [17, 12]"))
    edited = build_scenario(expand(load_sweep(path))[0])
    assert edited is not build_scenario(a) and edited.obstacles != build_scenario(a).obstacles
    assert parsed_scenario.cache_info().hits >= 1


def test_kept_floor_scene_and_lengths_give_the_results_of_a_fresh_start(tmp_path):
    path = write_sweep(tmp_path, block(seeds=2, dynamics="[kinematic, mujoco]"))
    groups = group_trials(expand(load_sweep(path)))
    kept = [_same(json.loads(o.result)) for g in groups for o in run_group(g)]  # second group: every cache warm
    fresh = []
    for g in groups:
        for t in g:
            clear_scenes()
            scenario = load_scenario(tmp_path / "tiny.yaml")
            settings = run_settings(dynamics=t.spec["dynamics"], time_limit_s=60)
            result = run_trial(scenario, "mpso", t.spec["seed"], settings=settings, plan=make_plan(scenario, t.spec))
            fresh.append(_same(result.to_dict()))
    assert kept == fresh and len(kept) == 4


def test_optimal_lengths_are_kept_per_scenario_object_and_handed_out_as_copies():
    sc = load_scenario("thesis-env3")
    first = optimal_lengths(sc, sc.robot.radius)
    first[:] = -1.0  # a caller editing its array
    again = optimal_lengths(sc, sc.robot.radius)
    assert (again > 0).all()
    assert again.tolist() == optimal_lengths(load_scenario("thesis-env3"), sc.robot.radius).tolist()


def test_robot_result_dict_is_asdicts_and_its_plan_the_callers_own():
    result = run_trial("thesis-env1", "mpso", 0, settings=run_settings(dynamics="kinematic", time_limit_s=10))
    for robot in result.robots:
        d = robot.to_dict()
        reference = asdict(robot) | {"final_position": list(robot.final_position),
                                     "trajectory": [list(p) for p in robot.trajectory],
                                     "events": [dict(e) for e in robot.events]}
        del reference["navigation"]
        assert json.dumps(d) == json.dumps(reference) and d["plan"]["path"]
        d["plan"]["path"].clear()
        assert robot.plan["path"] and robot.to_dict()["plan"]["path"]
