"""Physics trials on small scenes: metrics, statuses, determinism, observer, CLI (real MuJoCo)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml

# the hidden-style test floors have one home, beside the result goldens that run them too
from golden_results import EASY, SWAP, WALL

from epso.errors import InputError
from epso.scenario import load_scenario, scenario_from_dict
from sim.cli import main
from sim.scene import DEFAULT_TIMESTEP
from sim.trial import STATUSES, RunSettings, TrialResult, TrialSettings, run_settings, run_trial, write_result
from sim.trial.observer import TrialObserver
from sim.trial.result import planned_result

ROBOT_KEYS = [
    "name", "reached", "time_to_goal_s", "planned_length_m", "smoothed_length_m", "executed_length_m",
    "turn_points_planned", "turn_points_executed", "tracking_error_rms_m", "tracking_error_max_m",
    "min_clearance_m", "min_robot_separation_m", "shelf_contacts", "robot_contacts", "energy_j",
    "final_position", "status", "reason", "optimal_length_m", "spl", "barn_score", "jerk_linear", "jerk_angular",
    "min_ttc_s", "proximity_time_s", "trajectory", "events", "plan",
]
TOP_KEYS = [
    "schema", "scenario", "planner", "seed", "dynamics", "status", "planning_time_s", "setup_time_s", "wall_time_s",
    "sim_time_s", "sim_steps", "makespan_s", "sum_of_travel_s", "robots", "parameters", "versions",
]


@pytest.fixture(scope="module")
def easy_trial() -> TrialResult:
    return run_trial(scenario_from_dict(EASY), "epso-safe", 0)


def test_result_json_has_exactly_the_contract_keys(easy_trial):
    d = json.loads(easy_trial.to_json())
    assert list(d) == TOP_KEYS
    assert d["schema"] == 1 and d["status"] in STATUSES and d["dynamics"] == "mujoco"
    for r in d["robots"]:
        assert list(r) == ROBOT_KEYS
        assert isinstance(r["final_position"], list) and len(r["final_position"]) == 2
    for key in ("planner", "trial", "controller", "avoidance", "robot"):
        assert key in d["parameters"]


def test_plan_only_result_is_the_same_contract_without_driving(easy_trial):
    """One result writer: a plan-only result (sweeps' dynamics ``plan``) has the driven result's leading
    keys in the same order and no key the contract lacks; its robots' keys are result keys."""
    from epso.planners import plan

    d = json.loads(json.dumps(planned_result(plan(scenario_from_dict(EASY), "epso-safe", 0))))
    driven = json.loads(easy_trial.to_json())
    assert list(d) == [k for k in TOP_KEYS if k in d] and set(d) == set(TOP_KEYS) - {"makespan_s", "sum_of_travel_s"}
    assert list(d)[:11] == list(driven)[:11]
    assert d["dynamics"] == "plan" and d["sim_steps"] == 0 and d["status"] == "success"
    assert all(set(r) <= set(ROBOT_KEYS) and r["plan"]["reached_goal"] for r in d["robots"])
    assert d["wall_time_s"] == d["planning_time_s"] + d["setup_time_s"]


def test_collision_free_run_succeeds_and_follows_its_path(easy_trial):
    r = easy_trial
    assert r.status == "success", r.message
    s = scenario_from_dict(EASY)
    for rb, spec in zip(r.robots, s.robots, strict=True):
        tracked = rb.smoothed_length_m or rb.planned_length_m
        assert rb.reached
        assert rb.executed_length_m == pytest.approx(tracked, rel=0.10)
        assert rb.tracking_error_rms_m < 0.3
        assert rb.time_to_goal_s == pytest.approx(tracked / s.robot.cruise_speed, rel=0.25)
        assert rb.shelf_contacts == 0 and rb.robot_contacts == 0
        assert math.dist(rb.final_position, spec.goal) <= 0.5
        assert rb.min_clearance_m > s.robot.radius
        assert rb.energy_j > 0
    assert r.sim_steps == pytest.approx(r.sim_time_s / DEFAULT_TIMESTEP, abs=1)


def test_head_on_swap_finishes_without_robot_contact_in_yield_mode():
    paths = [np.array([[3, 5], [17, 5]], float), np.array([[17, 5], [3, 5]], float)]
    r = run_trial(scenario_from_dict(SWAP), "straight", 0, settings=run_settings(avoidance="yield"), plan=paths)
    assert r.status == "success", r.message
    assert all(x.robot_contacts == 0 for x in r.robots)
    assert min(x.min_robot_separation_m for x in r.robots) > 2 * 0.35
    # priority: robot a (first) keeps its line; b steps aside and comes back
    a, b = r.robots
    assert a.tracking_error_max_m < 0.1 < b.tracking_error_max_m
    assert b.time_to_goal_s > a.time_to_goal_s


def test_x_crossing_at_an_obtuse_angle_finishes_without_robot_contact():
    # the thesis maps' robot1/robot2 meeting: 136 degrees between headings, same arrival time
    cross = {"name": "cross", "world": {"width": 30, "height": 18},
             "robots": [{"name": "a", "start": [27, 14], "goal": [3, 4]},
                        {"name": "b", "start": [3, 14], "goal": [27, 4]}]}
    paths = [np.array([[27, 14], [3, 4]], float), np.array([[3, 14], [27, 4]], float)]
    for dynamics in ("mujoco", "kinematic"):
        r = run_trial(scenario_from_dict(cross), "straight", 0, settings=run_settings(dynamics=dynamics), plan=paths)
        assert r.status == "success", (dynamics, r.message)
        assert min(x.min_robot_separation_m for x in r.robots) > 2 * 0.35 + 0.1


def test_head_on_swap_without_avoidance_collides():
    paths = [np.array([[3, 5], [17, 5]], float), np.array([[17, 5], [3, 5]], float)]
    r = run_trial(scenario_from_dict(SWAP), "straight", 0, settings=run_settings(avoidance="none", stuck_time_s=3),
                  plan=paths)
    assert r.status == "collision"
    assert all(x.robot_contacts > 0 for x in r.robots)


def test_robot_commanded_into_a_wall_is_a_collision_with_contacts():
    into_wall = [np.array([[5, 5], [9.8, 5]], float)]  # ends inside the right wall (x in [9, 10])
    r = run_trial(scenario_from_dict(WALL), "into-wall", 0, settings=run_settings(avoidance="none", stuck_time_s=3),
                  plan=into_wall)
    assert r.status == "collision", r.message
    assert r.robots[0].shelf_contacts > 0
    assert r.robots[0].min_clearance_m < 0.35 + 0.05  # its body reached the wall
    assert not r.robots[0].reached


def test_yield_safety_stop_halts_before_the_wall_and_reports_stuck():
    into_wall = [np.array([[5, 5], [9.8, 5]], float)]
    r = run_trial(scenario_from_dict(WALL), "into-wall", 0, settings=run_settings(stuck_time_s=3), plan=into_wall)
    assert r.status == "stuck", r.message
    assert r.robots[0].shelf_contacts == 0
    gap = 9.0 - r.robots[0].final_position[0] - 0.35
    assert 0.1 < gap < 0.5


def test_injected_nan_control_is_unstable(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT for the warning

    def hook(t: float, wheels: np.ndarray) -> None:
        if t > 1.0:
            wheels[0, 0] = np.nan

    r = run_trial(scenario_from_dict(EASY), "epso-safe", 0, control_hook=hook)
    assert r.status == "unstable"
    assert "BADCTRL" in r.message
    assert r.sim_time_s < 2.0


def test_injected_nan_in_the_twin_is_unstable():
    def hook(t: float, wheels: np.ndarray) -> None:
        if t > 1.0:
            wheels[:] = np.nan

    r = run_trial(scenario_from_dict(EASY), "epso-safe", 0, settings=run_settings(dynamics="kinematic"),
                  control_hook=hook)
    assert r.status == "unstable"


def test_same_seed_gives_identical_result_json(tmp_path):
    def strip(path):
        d = json.loads(path.read_text())
        d.pop("wall_time_s")  # timings are the only fields that may differ between runs
        d.pop("planning_time_s"), d.pop("setup_time_s")
        return d

    s = scenario_from_dict(EASY)
    a = write_result(run_trial(s, "mpso", 3), tmp_path / "a" / "result.json")
    b = write_result(run_trial(s, "mpso", 3), tmp_path / "b" / "result.json")
    assert strip(a) == strip(b)
    c = write_result(run_trial(s, "mpso", 4), tmp_path / "c" / "result.json")
    assert strip(c) != strip(a)


def test_timeout_when_the_time_limit_is_short():
    r = run_trial(scenario_from_dict(EASY), "epso-safe", 0, settings=run_settings(time_limit_s=3.0))
    assert r.status == "timeout"
    assert r.sim_time_s == pytest.approx(3.0, abs=0.05)
    assert all(x.time_to_goal_s is None for x in r.robots)


def test_default_time_limit_is_three_times_the_longest_path_at_cruise(easy_trial):
    longest = max(x.smoothed_length_m for x in easy_trial.robots)
    assert easy_trial.parameters["trial"]["time_limit_s"] == pytest.approx(max(10.0, 3 * longest))


def test_bad_arguments_are_input_errors():
    s = scenario_from_dict(EASY)
    with pytest.raises(InputError, match="dynamics"):
        run_trial(s, "epso-safe", 0, settings=run_settings(dynamics="rigid"))
    with pytest.raises(InputError, match="avoidance"):
        run_trial(s, "epso-safe", 0, settings=run_settings(avoidance="polite"))
    with pytest.raises(InputError, match="time_limit"):
        run_trial(s, "epso-safe", 0, settings=run_settings(time_limit_s=-1))
    with pytest.raises(InputError, match="time_limit_s: must be between 0.01 and 36000"):
        run_trial(s, "epso-safe", 0, settings=run_settings(time_limit_s=1e12))  # would preallocate petabytes
    with pytest.raises(InputError, match="planner"):
        run_trial(s, "astar", 0)
    with pytest.raises(InputError, match="time_limit: unknown parameter .*known: dynamics, avoidance"):
        run_settings(time_limit=3.0)  # the old keyword: refused, naming the known keys
    with pytest.raises(InputError, match="timestep_s: must be between"):  # a value built by hand is checked too
        run_trial(s, "epso-safe", 0, settings=RunSettings(trial=TrialSettings(timestep_s=1.0)))
    with pytest.raises(InputError, match="swarm_size: must be between"):  # planner overrides reach the planner
        run_trial(s, "epso-safe", 0, settings=run_settings(planner={"swarm_size": 0}))


class Recorder(TrialObserver):
    """A real observer that keeps what it is told."""

    def __init__(self, fail_at_step: int | None = None) -> None:
        self.calls: list[str] = []
        self.steps: list[int] = []
        self.events: list[str] = []
        self.finished = "not called"
        self.fail_at_step = fail_at_step
        self.ray_shapes = set()

    def on_start(self, scenario, plans, parameters):
        self.calls.append("start")
        assert "trial" in parameters

    def on_step(self, step, sim_time, positions, quaternions, metrics):
        assert positions.shape == (2, 3) and quaternions.shape == (2, 4)
        assert set(metrics) == {"speed", "tracking_error", "clearance", "wheel_speed_left", "wheel_speed_right"}
        self.steps.append(step)
        self.last_position = positions[:, :2].copy()
        if self.fail_at_step is not None and len(self.steps) == self.fail_at_step:
            raise RuntimeError("observer failed on purpose")

    def on_rays(self, step, sim_time, origins, directions, distances):
        self.ray_shapes.add((origins.shape, directions.shape, distances.shape))

    def on_event(self, step, sim_time, text, level="INFO"):
        self.events.append(text)

    def on_finish(self, result):
        self.finished = result


def test_observer_hears_start_steps_rays_events_and_finish():
    obs = Recorder()
    r = run_trial(scenario_from_dict(EASY), "epso-safe", 0, observer=obs)
    assert obs.calls == ["start"] and obs.finished is r
    assert obs.steps == sorted(obs.steps) and len(obs.steps) == len(r.trajectory)
    assert obs.ray_shapes == {((2, 15, 3), (2, 15, 3), (2, 15))}
    assert sum("goal reached" in e for e in obs.events) == 2
    assert any(e.startswith("status: success") for e in obs.events)
    np.testing.assert_allclose(obs.last_position, [x.final_position for x in r.robots])


def test_observer_finish_is_called_with_none_when_the_trial_raises():
    obs = Recorder(fail_at_step=10)
    with pytest.raises(RuntimeError, match="on purpose"):
        run_trial(scenario_from_dict(EASY), "epso-safe", 0, observer=obs)
    assert obs.finished is None


# --------------------------------------------------------------------------- CLI


@pytest.fixture()
def easy_file(tmp_path):
    path = tmp_path / "easy.yaml"
    path.write_text(yaml.safe_dump(EASY))
    return path


def test_cli_trial_writes_result_json_and_exits_0(easy_file, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["trial", str(easy_file), "--planner", "epso-safe", "--seed", "0", "--out", str(out)]) == 0
    d = json.loads((out / "result.json").read_text())
    assert d["status"] == "success" and list(d) == TOP_KEYS
    text = capsys.readouterr().out
    assert "r1 reached" in text and "epso-safe" in text
    assert not list(out.glob(".result-*"))  # no temp file left behind


def test_cli_trial_comma_list_writes_one_result_per_planner(easy_file, tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["trial", str(easy_file), "--planner", "mpso-tuned,epso-safe", "--out", str(out),
                 "--dynamics", "kinematic"])
    assert code == 0
    for name in ("mpso-tuned", "epso-safe"):
        d = json.loads((out / name / "result.json").read_text())
        assert d["planner"] == name and d["dynamics"] == "kinematic"
    header = [line for line in capsys.readouterr().out.splitlines() if line.startswith("planner")][0]
    assert header.split()[1:] == ["mpso-tuned", "epso-safe"]


def test_cli_trial_failure_exits_1_and_says_why(easy_file, tmp_path, capsys):
    code = main(["trial", str(easy_file), "--planner", "epso-safe", "--time-limit", "2", "--out", str(tmp_path)])
    assert code == 1
    assert "timeout" in capsys.readouterr().err
    assert json.loads((tmp_path / "result.json").read_text())["status"] == "timeout"


def test_cli_trial_exit_zero_reports_the_failure_but_exits_0(easy_file, tmp_path, capsys):
    """--exit-zero (the quick start's): a trial that ran but did not succeed is a result, said on stderr."""
    code = main(["trial", str(easy_file), "--planner", "epso-safe", "--time-limit", "2", "--out", str(tmp_path),
                 "--exit-zero"])
    assert code == 0
    assert "trial did not succeed: epso-safe ended timeout" in capsys.readouterr().err
    assert json.loads((tmp_path / "result.json").read_text())["status"] == "timeout"
    assert main(["trial", str(easy_file), "--planner", "astar", "--exit-zero"]) == 2  # bad input still exits 2


@pytest.mark.parametrize(
    "extra",
    [["--planner", "astar"], ["--planner", "epso-safe", "--dynamics", "rigid"],
     ["--planner", "epso-safe", "--time-limit", "-3"], ["--planner", "epso-safe", "--record", "x.txt"],
     ["--planner", "mpso,mpso"]],
)
def test_cli_trial_bad_input_exits_2(easy_file, extra, capsys):
    assert main(["trial", str(easy_file), *extra]) == 2
    assert capsys.readouterr().err.startswith("error: ")


# --------------------------------------------------------------------------- thesis maps (slow)


@pytest.mark.slow
@pytest.mark.parametrize("env", ["thesis-env1", "thesis-env2", "thesis-env3"])
@pytest.mark.parametrize("planner", ["mpso", "epso-safe"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_thesis_maps_succeed_with_no_shelf_contact(env, planner, seed):
    """Every plan that reaches its goal is driven there without a contact. Under the default reading
    (chosen out of sample, docs/planners.md) faithful mpso's swarm falls into env2's shelf pocket for
    seed 1 (robot2's plan ends 34 m short: plan_failed, not driven), the known cost of that reading;
    epso-safe plans every robot everywhere."""
    r = run_trial(load_scenario(env), planner, seed)
    expected_plan_failures = {("mpso", "thesis-env2", 1): {"robot2"}}.get((planner, env, seed), set())
    assert {x.name for x in r.robots if x.status == "plan_failed"} == expected_plan_failures, r.message
    assert all(x.status == "success" for x in r.robots if x.name not in expected_plan_failures), r.message
    assert all(x.shelf_contacts == 0 and x.robot_contacts == 0 for x in r.robots)


def test_cli_trial_record_writes_a_recording(easy_file, tmp_path):
    rrd = tmp_path / "run" / "trial.rrd"
    code = main(["trial", str(easy_file), "--planner", "epso-safe", "--out", str(tmp_path / "run"),
                 "--record", str(rrd), "--dynamics", "kinematic"])
    assert code == 0
    assert rrd.is_file() and rrd.stat().st_size > 1000


def test_cli_trial_shows_a_progress_bar_on_a_tty_stderr(easy_file, monkeypatch, capsys):
    import io
    import sys

    class TtyErr(io.StringIO):
        def isatty(self) -> bool:
            return True

    err = TtyErr()
    monkeypatch.setattr(sys, "stderr", err)
    assert main(["trial", str(easy_file), "--planner", "epso-safe", "--dynamics", "kinematic"]) == 0
    assert "sim-s" in err.getvalue() and "epso-safe seed 0" in err.getvalue()


def test_touch_counter_counts_distinct_events_with_debounce():
    from sim.trial.metrics import TouchCounter

    tc = TouchCounter(1, 2, release_s=0.1)
    on, off = np.array([[True, False]]), np.array([[False, False]])
    for t, flags in [(0.00, on), (0.002, on), (0.004, off), (0.05, on), (0.30, off), (0.50, on)]:
        tc.update(flags, t)
    # one touch at 0, resumed within 0.1 s (same event), released, a new touch at 0.5 s
    assert tc.events.tolist() == [[2, 0]]
