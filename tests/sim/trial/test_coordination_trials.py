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


FLOOR_JOBS = [(f, "mujoco") for f in range(15)]  # about 6 s of CPU a floor since the compiled space-time search


def _study():  # noqa: ANN202
    """scripts/studies/adg_floors.py, the one home of the floor trial and its table row."""
    import importlib.util
    import sys

    from epso.paths import ROOT

    if "adg_floors" not in sys.modules:
        spec = importlib.util.spec_from_file_location("adg_floors", ROOT / "scripts" / "studies" / "adg_floors.py")
        sys.modules["adg_floors"] = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(sys.modules["adg_floors"])
    return sys.modules["adg_floors"]


def _adg_floor(job: tuple[int, str]):  # noqa: ANN202
    return _study().run_floor(*job)


@pytest.fixture(scope="module")
def adg_floors() -> dict[tuple[int, str], object]:
    """The floors' trials on two processes (independent trials; the suite's slowest group otherwise)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    _study()
    with ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("forkserver")) as pool:
        return dict(zip(FLOOR_JOBS, pool.map(_adg_floor, FLOOR_JOBS), strict=True))


@pytest.mark.slow
@pytest.mark.parametrize("job", FLOOR_JOBS, ids=lambda j: f"{j[1]}-floor{j[0]}")
def test_priority_under_adg_on_8_robot_warehouse_floors(job: tuple[int, str], adg_floors: dict) -> None:
    """Issue 25: our own priority plans executed by the action dependency graph (robots wait for the
    robots scheduled before them, not for a clock) end with no robot contact on every generated floor."""
    f = adg_floors[job]
    print(_study().row(f))  # the figures for the note (pytest -s)
    assert f.mode == "adg"
    assert f.robot_contacts == 0, f


@pytest.mark.slow
def test_the_floors_are_the_table_docs_mapf_gives(adg_floors: dict) -> None:
    """The 15 floors run here are docs/mapf.md's table (status and contacts exactly; the study
    scripts/studies/adg_floors.py writes it), so the page says what the suite runs."""
    study = _study()
    assert study.write_or_check_page([adg_floors[job] for job in FLOOR_JOBS]) == 0
