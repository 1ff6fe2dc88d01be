"""Per-robot status, reason, trajectory, events and plan in result.json; plan_failed before physics;
the yield sidestep in a narrow corridor (issue 11 items 7, 8, 9; issue 14 item 3), through the real CLI."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from golden_results import CORRIDOR

from sim.trial import TrialResult, load_result

ROOT = Path(__file__).resolve().parents[3]
EASY = {
    "name": "easy",
    "world": {"width": 20, "height": 20},
    "obstacles": [{"kind": "box", "name": "shelf", "min": [8, 7], "max": [12, 13]}],
    "robots": [{"name": "r1", "start": [3, 10], "goal": [17, 10]}, {"name": "r2", "start": [3, 3], "goal": [17, 3]}],
}
TRAP = {  # r2's goal sits in a closed box: no plan reaches it
    "name": "trap",
    "world": {"width": 20, "height": 12},
    "obstacles": [
        {"kind": "box", "name": "s", "min": [13.5, 6.5], "max": [16.5, 7]},
        {"kind": "box", "name": "n", "min": [13.5, 9], "max": [16.5, 9.5]},
        {"kind": "box", "name": "w", "min": [13.5, 7], "max": [14, 9]},
        {"kind": "box", "name": "e", "min": [16, 7], "max": [16.5, 9]},
    ],
    "robots": [{"name": "r1", "start": [2, 2.5], "goal": [18, 2.5]}, {"name": "r2", "start": [2, 8], "goal": [15, 8]}],
}


def trial(tmp_path: Path, scenario: dict | str, *args: str) -> tuple[subprocess.CompletedProcess, dict]:
    """Run ``python -m sim.cli trial`` in a subprocess; the process and its result.json."""
    if isinstance(scenario, dict):
        path = tmp_path / f"{scenario['name']}.yaml"
        path.write_text(yaml.safe_dump(scenario))
        scenario = str(path)
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(ROOT), MUJOCO_GL="egl")
    proc = subprocess.run([sys.executable, "-m", "sim.cli", "trial", scenario, "--out", str(out), *args],
                          capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert proc.returncode in (0, 1), proc.stderr
    return proc, json.loads((out / "result.json").read_text())


def test_every_robot_gets_status_reason_trajectory_events_and_plan(tmp_path):
    proc, d = trial(tmp_path, EASY, "--planner", "epso-safe", "--dynamics", "kinematic", "--time-limit", "6")
    assert proc.returncode == 1 and d["status"] == "timeout"
    for r in d["robots"]:
        assert r["status"] == "timeout" and "still driving at the time limit" in r["reason"]
        # the message names every robot that failed, not only the first
        assert f"{r['name']} timeout: still driving" in proc.stderr
        pts = r["trajectory"]
        assert pts[0] == pytest.approx([3, 10] if r["name"] == "r1" else [3, 3], abs=1e-3)
        assert pts[-1] == pytest.approx(r["final_position"], abs=1e-3)
        gaps = [math.dist(a, b) for a, b in zip(pts[:-2], pts[1:-1], strict=True)]
        assert min(gaps) >= 0.25 and len(pts) <= r["executed_length_m"] / 0.25 + 2
        assert set(r["plan"]) >= {"reached_goal", "collision_free", "length_m", "turn_points",
                                  "turn_points_resampled", "max_curvature_1pm", "min_clearance_m",
                                  "convergence", "path", "waypoints"}
        assert r["plan"]["length_m"] == pytest.approx(r["smoothed_length_m"])


def test_goal_events_carry_time_and_place(tmp_path):
    proc, d = trial(tmp_path, EASY, "--planner", "epso-safe", "--dynamics", "kinematic")
    assert proc.returncode == 0
    for r in d["robots"]:
        assert r["status"] == "success" and r["reason"].startswith("reached its goal at")
        goal = [e for e in r["events"] if e["kind"] == "goal"]
        assert len(goal) == 1 and goal[0]["t"] == pytest.approx(r["time_to_goal_s"])
        assert goal[0]["xy"] == pytest.approx(r["final_position"], abs=0.05)


def test_a_plan_that_misses_its_goal_is_plan_failed_before_physics(tmp_path):
    proc, d = trial(tmp_path, TRAP, "--planner", "epso-safe", "--dynamics", "kinematic")
    assert proc.returncode == 1 and d["status"] == "plan_failed"
    r1, r2 = d["robots"]
    assert r1["status"] == "success"
    assert r2["status"] == "plan_failed" and "not driven" in r2["reason"] and not r2["plan"]["reached_goal"]
    assert r2["executed_length_m"] == 0.0 and r2["energy_j"] == 0.0
    assert r2["events"][0] == {"t": 0.0, "kind": "stop", "xy": [2.0, 8.0]}
    assert "r2 plan_failed" in proc.stderr
    proc, d = trial(tmp_path, TRAP, "--planner", "epso-safe", "--dynamics", "kinematic", "--drive-anyway")
    r2 = d["robots"][1]
    assert r2["status"] == "plan_failed" and "driven anyway" in r2["reason"]
    assert d["parameters"]["trial"]["drive_anyway"] is True


def test_narrow_corridor_head_on_in_yield_mode_backs_out_instead_of_hitting_the_wall(tmp_path):
    proc, d = trial(tmp_path, CORRIDOR, "--planner", "epso-safe", "--seed", "0")
    assert all(r["plan"]["collision_free"] and r["plan"]["reached_goal"] for r in d["robots"])
    assert d["status"] == "success", proc.stderr
    assert all(r["shelf_contacts"] == 0 and r["robot_contacts"] == 0 for r in d["robots"])
    b = d["robots"][1]  # the lower-priority robot reversed out past the corridor's east end, then came back
    assert max(x for x, _ in b["trajectory"]) > 18.5 and b["tracking_error_max_m"] > 0.5


def test_corridor_without_passing_place_ends_stuck_with_the_deadlock_named(tmp_path):
    proc, d = trial(tmp_path, "corridor-deadlock", "--planner", "epso-safe", "--seed", "0")
    assert d["status"] == "stuck"
    assert all(r["shelf_contacts"] == 0 and r["robot_contacts"] == 0 for r in d["robots"])
    assert all(r["status"] == "stuck" and "deadlocked head-on with" in r["reason"] for r in d["robots"])
    assert "robot-a stuck" in proc.stderr and "robot-b stuck" in proc.stderr


def test_old_result_files_still_load(tmp_path):
    old = json.loads((ROOT / "tests" / "golden" / "results" / "case-wall-drive-none.json").read_text())
    for r in old["robots"]:
        for key in ("status", "reason", "trajectory", "events", "plan"):
            r.pop(key, None)
    old["parameters"]["trial"].pop("drive_anyway", None)
    path = tmp_path / "result.json"
    path.write_text(json.dumps(old))
    res = load_result(path)
    assert isinstance(res, TrialResult) and res.status == "collision"
    assert res.robots[0].status == "collision" and res.robots[0].trajectory == () and res.robots[0].plan is None


GOLDEN = ROOT / "tests" / "golden" / "results"


def test_contact_events_say_when_where_and_with_what():
    d = json.loads((GOLDEN / "case-head-on-swap-none.json").read_text())
    for r in d["robots"]:
        contacts = [e for e in r["events"] if e["kind"] == "contact"]
        assert len(contacts) == r["robot_contacts"] > 0 and contacts[0]["with"] == "robot"
        assert 4.0 < contacts[0]["t"] < d["sim_time_s"] and 8.5 < contacts[0]["xy"][0] < 11.5


def test_yield_mode_trials_with_collision_free_plans_never_touch_a_shelf():
    checked = 0
    for path in sorted(GOLDEN.glob("thesis-*-yield.json")):
        d = json.loads(path.read_text())
        if all(r["plan"]["collision_free"] for r in d["robots"]):
            checked += 1
            assert all(r["shelf_contacts"] == 0 for r in d["robots"]), path.name
    assert checked >= 30
