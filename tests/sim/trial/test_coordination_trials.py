"""Coordination under real MuJoCo: planned priority coordination with no reactive rescue, and
ORCA, on issue 16's crowded cases; the corridor deadlock ends plan_failed (not a collision);
the CLI flags; priority plans executed by the ADG on the 8-robot generated warehouse floors (issue 25).
The 16-robot trials take about a minute each: slow-marked."""

from __future__ import annotations

import json

import pytest

from sim.cli import main
from sim.trial import run_settings, run_trial


def _clean_success(r) -> None:  # noqa: ANN001
    assert r.status == "success", r.message
    assert sum(x.robot_contacts for x in r.robots) == 0
    assert sum(x.shelf_contacts for x in r.robots) == 0


def test_corridor_swap_with_a_bay_priority_no_avoidance() -> None:
    r = run_trial("corridor-bay", "epso-safe", 0, settings=run_settings(avoidance="none", coordination="priority"))
    _clean_success(r)
    d = r.to_dict()
    coord = d["parameters"]["planner"]["coordination"]
    assert coord["ok"] and coord["methods"]["robot-a"] == "spacetime" and coord["repairs"] == 1
    for robot in d["robots"]:  # each robot's plan JSON in the result carries the coordinated timing
        assert len(robot["plan"]["timing"]) == len(robot["plan"]["path"])
    assert "timing" in d["parameters"]  # the timed tracker's settings
    times = [x.time_to_goal_s for x in r.robots]
    assert d["makespan_s"] == pytest.approx(max(times))
    assert d["sum_of_travel_s"] == pytest.approx(sum(times))
    assert min(x.min_robot_separation_m for x in r.robots) > 0.7


def test_corridor_without_passing_place_is_plan_failed_naming_the_deadlock() -> None:
    r = run_trial("corridor-deadlock", "epso-safe", 0, settings=run_settings(avoidance="none", coordination="priority"))
    assert r.status == "plan_failed"
    # the trial message names every failing robot with its reason; each reason names the deadlock
    assert "robot-a plan_failed: deadlock:" in r.message and "robot-b" in r.message
    assert all(x.status == "plan_failed" and x.reason.startswith("deadlock:") for x in r.robots)
    assert all(x.robot_contacts == 0 and x.shelf_contacts == 0 for x in r.robots)


def test_cli_flags(tmp_path, capsys) -> None:  # noqa: ANN001
    code = main(["trial", "corridor-deadlock", "--planner", "mpso", "--coordination", "priority",
                 "--avoidance", "none", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 1 and "plan_failed" in err and "deadlock" in err
    d = json.loads((tmp_path / "result.json").read_text())
    assert set(d["parameters"]["planner"]["coordination"]["conflict"]) == {"robot-a", "robot-b"}
    assert d["makespan_s"] is None and d["sum_of_travel_s"] is None
    assert main(["trial", "circle-8", "--planner", "mpso", "--priority", "random"]) == 2
    assert "--priority" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("case", ["circle-8", "crossing-16"])
def test_priority_coordination_needs_no_reactive_rescue(case: str) -> None:
    r = run_trial(case, "epso-safe", 0, settings=run_settings(avoidance="none", coordination="priority"))
    _clean_success(r)
    assert min(x.min_robot_separation_m for x in r.robots) > 0.8


@pytest.mark.slow
@pytest.mark.parametrize("case", ["circle-8", "crossing-16"])
def test_orca_gets_the_crowd_through(case: str) -> None:
    r = run_trial(case, "epso-safe", 0, settings=run_settings(avoidance="orca"))
    _clean_success(r)


FLOORS = range(15)


def _adg_floor(floor: int) -> tuple[str, str, int, int, str, float | None]:
    """One generated 8-robot warehouse floor, priority-planned and executed by the ADG under MuJoCo:
    (status, message, robot contacts, shelf contacts, execution mode, makespan)."""
    from epso.generate import generate

    r = run_trial(generate("warehouse", floor, robots=8), "epso-safe", 0,
                  settings=run_settings(avoidance="none", coordination="priority", execution="adg"))
    return (r.status, r.message, sum(x.robot_contacts for x in r.robots), sum(x.shelf_contacts for x in r.robots),
            r.parameters["execution"]["mode"], r.makespan_s)


@pytest.fixture(scope="module")
def adg_floors() -> dict[int, tuple]:
    """The 15 floors' trials on two processes (independent trials; the suite's slowest group otherwise)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("forkserver")) as pool:
        return dict(zip(FLOORS, pool.map(_adg_floor, FLOORS), strict=True))


@pytest.mark.slow
@pytest.mark.parametrize("floor", FLOORS)
def test_priority_under_adg_on_8_robot_warehouse_floors(floor: int, adg_floors: dict[int, tuple]) -> None:
    """Issue 25: our own priority plans executed by the action dependency graph (robots wait for the
    robots scheduled before them, not for a clock) end with no robot contact on every generated floor."""
    status, message, robot_contacts, shelf_contacts, mode, makespan = adg_floors[floor]
    print(f"warehouse floor {floor}: {status}, robot/shelf contacts {robot_contacts}/{shelf_contacts}, "
          f"makespan {makespan} s, {message}")  # the figures for the note (pytest -s)
    assert mode == "adg"
    assert robot_contacts == 0, (status, message)
