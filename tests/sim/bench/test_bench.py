"""epso-sim bench: the JSON report's structure and arithmetic (tests check correctness, never timings).

One ``epso-sim bench --quick --json`` run (about 10 s) feeds every test: every figure has a
finite value, a baseline and a ratio equal to value / baseline, goals are applied as stated,
the per-particle loop found the same best waypoints as the vectorised swarm, the raw baseline
replayed exactly the trial's physics, and the table shows the goals. No test relates two
timings to each other (on a loaded machine any ordering of two measurements can flip); a
figure that is a difference of timings carries its spread and a within-noise flag instead.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import statistics
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from sim.bench import SECTIONS, format_report
from sim.bench.common import CONTROL_SUBSTEPS
from sim.cli import main
from sim.scene import DEFAULT_TIMESTEP

ROOT = Path(__file__).resolve().parents[3]


class _TtyErr(io.StringIO):
    """A stderr that says it is a terminal, so the command shows its progress bar."""

    def isatty(self) -> bool:
        return True


@pytest.fixture(scope="module")
def run() -> tuple[dict, str]:
    """The parsed JSON of one quick bench run through sim.cli.main, and what it wrote on stderr."""
    out, err = io.StringIO(), _TtyErr()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["bench", "--quick", "--json"])
    assert code == 0
    return json.loads(out.getvalue()), err.getvalue()


@pytest.fixture(scope="module")
def report(run: tuple[dict, str]) -> dict:
    return run[0]


def _positive(x: float) -> bool:
    return isinstance(x, int | float) and math.isfinite(x) and x > 0


def _finite(x: float) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def test_schema_and_machine(report: dict) -> None:
    assert report["schema"] == 1
    assert set(SECTIONS) <= set(report)
    m = report["machine"]
    assert m["cpu_count"] >= 1
    assert m["mujoco"] == mujoco.__version__
    assert m["numpy"] == np.__version__
    assert m["python"] == ".".join(map(str, sys.version_info[:3]))
    assert report["settings"]["plan_repeats"] == 3  # --quick


def test_every_figure_has_a_baseline_and_a_consistent_ratio(report: dict) -> None:
    for name in SECTIONS:
        figures = report[name]["figures"]
        assert figures, name
        for f in figures:
            assert _finite(f["value"]) and _finite(f["baseline"]) and f["baseline"] != 0, f
            assert f["baseline_name"], f
            assert f["ratio"] == pytest.approx(f["value"] / f["baseline"], rel=1e-12), f
            if f["goal"]:
                op, bound = f["goal"].split()
                assert f["met"] == (f["ratio"] >= float(bound) if op == ">=" else f["ratio"] <= float(bound)), f
            else:
                assert f["met"] is None


def test_goals_are_the_issue_s(report: dict) -> None:
    goals = {(s, f["name"]): f["goal"] for s in SECTIONS for f in report[s]["figures"] if f["goal"]}
    assert goals == {
        ("planning", "swarm search"): ">= 50",
        **{("planning", f"planning share {name}"): "<= 0.05" for name in ("mpso", "epso", "mpso-tuned", "epso-safe")},
        ("trial", "trial loop"): ">= 0.8",
        ("recording", "trial wall, recording"): "<= 1.1",
        ("speed", "loop vs raw, 3 robots"): ">= 0.9",
        ("speed", "loop vs raw, 16 robots"): ">= 0.97",
        ("speed", "sim-s per CPU-s, twin 3"): ">= 3",
        ("speed", "2 workers vs 1"): ">= 1.7",
        ("speed", "validate start-up (CPU)"): "<= 0.3",
        ("startup", "fresh trial (CPU)"): "<= 1.2",
        ("startup", "planning+set-up of trial wall"): "<= 0.1",
        ("mapf", "ADG run"): ">= 0.5",
        ("mapf", "peak RSS (process)"): "<= 1",
    }


def test_startup_figures_are_measured_in_this_run(report: dict) -> None:
    st = report["startup"]
    assert st["runs"] == 1 and len(st["trial"]["cpu_rounds"]) == 1
    # each is one measurement, so each is positive; no relation between two timings is tested (issue 28)
    assert all(_positive(x) for x in (st["trial"]["cpu_s"], st["import_mujoco_cpu_s"], st["python_pass_cpu_s"]))
    assert 0 < st["trial"]["planning_share"] < 1


def test_speed_figures_are_measured_in_this_run(report: dict) -> None:
    sp = report["speed"]
    assert set(sp["loop"]) == {"1", "3", "16"}
    for n, r in sp["loop"].items():
        assert r["robots"] == int(n) and r["sim_time_s"] == pytest.approx(sp["time_limit_s"])
        assert r["replay_final_diff_m"] == 0.0  # the raw baseline replayed exactly the trial's physics
        assert len(r["loop_cpu_s_rounds"]) == len(r["raw_cpu_s_rounds"]) == r["repeats"] == 3
        assert r["loop_cpu_s"] == statistics.median(r["loop_cpu_s_rounds"])
        for key in ("loop_steps_per_cpu_s", "raw_steps_per_cpu_s", "physics_us_per_robot_tick"):
            assert _positive(r[key]), key  # a rate of one measurement is positive; relations are not tested
        _check_difference_noise(r, "loop_python_us_per_tick")
    assert sp["twin"]["dynamics"] == "kinematic" and sp["twin"]["sim_s_per_cpu_s"] > 0
    for dyn, r in sp["fused"].items():  # the fused tick against the plain loop on the same trial
        assert r["dynamics"] == dyn and len(r["rounds"]["plain"]) == len(r["rounds"]["fused"]) == 3
        assert r["fused_loop_cpu_s"] == statistics.median(r["rounds"]["fused"]) and _positive(r["plain_loop_cpu_s"])
    w = sp["workers"]
    assert w["trials"] == 6 and w["wall_1_s"] > 0 and w["speedup"] == pytest.approx(w["wall_1_s"] / w["wall_2_s"])
    assert _positive(sp["startup"]["python_pass_cpu_s"]) and _positive(sp["startup"]["validate_cpu_s"])


def _check_difference_noise(r: dict, name: str) -> None:
    """A difference of timings is the difference of the medians, with its rounds, noise and flag consistent."""
    rounds, noise, within = r[f"{name}_rounds"], r[f"{name}_noise"], r[f"{name}_within_noise"]
    assert len(rounds) == r["repeats"] and all(_finite(x) for x in rounds)
    assert noise == pytest.approx((max(rounds) - min(rounds)) / 2)
    assert within == (r[name] <= 0 or abs(r[name]) <= noise)


def test_a_difference_that_noise_made_negative_is_flagged_not_refused() -> None:
    """The arithmetic of the within-noise flag on planted timings (no clock involved)."""
    from sim.bench.speed import difference_noise

    negative = difference_noise([1.00, 1.02, 0.98], [1.01, 1.00, 1.00], 1e6 / 100, "x")
    assert negative["x_rounds"] == pytest.approx([-100.0, 200.0, -200.0])
    assert negative["x_noise"] == pytest.approx(200.0) and negative["x_within_noise"]
    clear = difference_noise([2.0, 2.1, 2.05], [1.0, 1.0, 1.01], 1.0, "x")
    assert not clear["x_within_noise"] and clear["x_noise"] == pytest.approx(0.05)
    assert difference_noise([1.0], [2.0], 1.0, "x")["x_noise"] is None


def test_planning_loop_baseline_is_the_same_search(report: dict) -> None:
    p = report["planning"]
    sw = p["swarm"]
    assert sw["same_result_max_diff_m"] < 1e-9
    assert sw["same_fitness_max_diff"] < 1e-9
    assert sw["evaluations_per_search"] == 3 * 80 * 11  # robots x swarm size x (inner iterations + 1)
    assert sw["vectorised_evals_per_s"] == pytest.approx(sw["evaluations_per_search"] / sw["vectorised_s"])
    assert sw["loop_evals_per_s"] == pytest.approx(sw["evaluations_per_search"] / sw["loop_s"])
    assert sw["speedup"] == pytest.approx(sw["vectorised_evals_per_s"] / sw["loop_evals_per_s"])
    speed = next(f for f in p["figures"] if f["name"] == "swarm search")
    assert speed["value"] == sw["vectorised_evals_per_s"] and speed["baseline"] == sw["loop_evals_per_s"]
    for planner in ("mpso", "epso", "epso-safe"):
        r = p["plans"][planner]
        assert 0 < r["min_s"] <= r["mean_s"] and r["evaluations"] > 0
        assert r["evals_per_s"] == pytest.approx(r["evaluations"] / r["mean_s"])
    mpso = next(f for f in p["figures"] if f["name"] == "plan time mpso")
    assert mpso["ratio"] == 1.0


def test_physics_rates_with_and_without_rangefinders(report: dict) -> None:
    ph = report["physics"]
    assert ph["with_rays"]["rangefinders"] == 3 * 15 and ph["without_rays"]["rangefinders"] == 0
    for key in ("with_rays", "without_rays", f"rays_every_{CONTROL_SUBSTEPS}"):
        r = ph[key]
        assert _positive(r["steps_per_s"]) and _positive(r["steps_per_cpu_s"])
        assert r["sim_s_per_wall_s"] == pytest.approx(r["steps_per_s"] * ph["timestep_s"])
        assert r["us_per_step_cpu"] == pytest.approx(1e6 / r["steps_per_cpu_s"])
    cost = 1 - ph["with_rays"]["steps_per_cpu_s"] / ph["without_rays"]["steps_per_cpu_s"]
    assert ph["rays_cost_fraction"] == pytest.approx(cost)
    values = {f["name"]: f["value"] for f in ph["figures"]}
    assert values["mj_step, rays every step"] == ph["with_rays"]["steps_per_cpu_s"]


def test_trial_loop_against_raw_steps_of_the_same_model(report: dict) -> None:
    t = report["trial"]
    assert t["substeps"] == CONTROL_SUBSTEPS and t["control_rate_hz"] == pytest.approx(25.0)
    assert t["sim_steps"] > 0 and t["sim_time_s"] == pytest.approx(t["sim_steps"] * DEFAULT_TIMESTEP)
    assert t["sim_time_s"] <= report["settings"]["trial_time_limit"] + 0.1
    for key in ("loop_steps_per_cpu_s", "raw_sensors_per_cpu_s", "raw_control_rate_per_cpu_s",
                "raw_physics_per_cpu_s", "raw_control_rate_per_wall_s", "wall_s", "loop_wall_s"):
        assert _positive(t[key]), key
    by_base = {f["baseline_name"]: f for f in t["figures"]}
    goal = by_base[f"same controls, rays every {CONTROL_SUBSTEPS}"]
    assert goal["value"] == t["loop_steps_per_cpu_s"] and goal["baseline"] == t["raw_control_rate_per_cpu_s"]
    assert by_base["raw mj_step, same steps"]["baseline"] == pytest.approx(
        t["sim_steps"] / t["raw_control_rate_per_wall_s"])


def test_recording_overhead_and_file(report: dict) -> None:
    r = report["recording"]
    w = r["wall_s"]
    assert all(_positive(w[v]) for v in ("none", "null", "record"))
    assert r["overhead_record_vs_none"] == pytest.approx(w["record"] / w["none"] - 1, abs=2e-3)
    assert r["file_bytes"] > 10_000 and r["recorded_steps"] > 0
    assert r["bytes_per_recorded_step"] == pytest.approx(r["file_bytes"] / r["recorded_steps"], abs=0.1)
    assert _finite(r["recorder_own_share_of_wall"]) and r["recorder_own_share_of_wall"] >= 0
    assert len(r["wall_s_all"]["record"]) == r["repeats"] == 3


def test_progress_on_a_tty_stderr_and_nothing_else(run: tuple[dict, str]) -> None:
    err = run[1]
    assert "recording" in err and "run" in err  # tqdm's description and unit
    assert "Traceback" not in err


def test_table_shows_every_figure_with_its_goal(report: dict) -> None:
    text = format_report(report)
    for name in SECTIONS:
        assert f"{name} (" in text
        for f in report[name]["figures"]:
            assert f["name"] in text and f["baseline_name"] in text
    assert text.count(" met") + text.count("NOT MET") >= 3
    assert ">= 50" in text and ">= 0.8" in text and "<= 1.1" in text


def test_part_runs_only_that_part_with_the_keys_the_old_printers_had() -> None:
    """``--part physics`` (what the old bench_step printer showed): only that section, with its numbers;
    a part that does not exist is one error line and exit 2."""
    from dataclasses import replace

    from sim.bench import QUICK, run_bench

    got = json.loads(json.dumps(run_bench(replace(QUICK, step_steps=200, step_repeats=1), parts=("physics",))))
    assert [k for k in got if k in SECTIONS] == ["physics"]
    assert 0 < got["physics"]["rays_cost_fraction"] < 1 and got["physics"]["figures"]
    assert "physics (" in format_report(got) and "trial (" not in format_report(got)
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        assert main(["bench", "--part", "planing"]) == 2
    assert err.getvalue().strip().splitlines() == [
        "error: --part: must be one of planning, physics, trial, recording, speed, startup, envs, estimators, "
        "mapf (got 'planing')"]
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit):
        main(["bench", "--help"])
    assert all(name in " ".join(out.getvalue().split()) for name in SECTIONS)  # --help names every part


def test_env_steps_per_second_for_1_and_8_robots_mujoco_and_twin(report: dict) -> None:
    envs = report["envs"]
    assert [f["name"] for f in envs["figures"]] == [
        "env steps/s, mujoco 1", "env steps/s, mujoco 8", "env steps/s, kinematic 1", "env steps/s, kinematic 8",
        *(f"{k} {name}" for name in ("8 in process", "async x2", "batched 8 on 1", "batched 8 on 2",
                                     "batched 8 main+1") for k in ("vector", "CPU/step"))]
    vector = envs["vector"]["runs"]
    steps = envs["vector"]["steps"]
    assert [(r["envs"], r["processes"], r["env_steps"]) for r in vector.values()] == [
        (1, 1, steps), (8, 1, 8 * steps), (2, 2, 2 * steps), (8, 1, 8 * steps), (8, 2, 8 * steps), (8, 2, 8 * steps)]
    for name, r in vector.items():  # the workers, not this process, stepped the envs (in process: no workers)
        assert (r["worker_cpu_us_per_env_step"] > 0) == (name not in ("1 env, this process", "8 in process"))
        ratio = r["ratio_to_1_env"]
        assert ratio["min"] <= ratio["median"] <= ratio["max"]
    for run in envs["runs"].values():
        # the env was fed the loop's own commands: it drives the same ticks (the last the loop never stepped)
        assert run["env_steps"] in (run["loop_ticks"] - 1, run["loop_ticks"])


def test_estimators_part_times_compiled_and_numpy_amcl_on_the_same_ticks(report: dict) -> None:
    e = report["estimators"]
    assert e["robots"] == 3 and e["scan_rays"] == 72 and e["ticks"] >= 90  # 4 sim-s at 25 Hz
    assert e["same_estimate_max_diff_m"] < 1e-9  # the compiled filter answered as the numpy one
    assert len(e["cpu_s_rounds"]["amcl"]) == len(e["cpu_s_rounds"]["plain"]) == e["repeats"] == 2
    names = [(f["name"], f["baseline_name"]) for f in e["figures"]]
    assert names == [("amcl per tick", "numpy amcl, same ticks"), ("ekf per tick", "compiled amcl"),
                     ("odometry per tick", "compiled amcl")]
    assert all(f["unit"] == "ms" and f["goal"] == "" for f in e["figures"])


def test_mapf_part_runs_the_lacam_plan_under_adg(report: dict) -> None:
    m = report["mapf"]
    assert m["agents"] == 20 and m["sim_s"] == pytest.approx(m["time_limit_s"], abs=0.01)  # --quick
    assert m["plan_makespan_steps"] > 10 and m["loop_cpu_s"] > 0 and m["step_asleep_ms"] < m["step_awake_ms"]
    assert 0 < m["advance_cpu_s"] <= m["loop_cpu_s"]  # the physics' share of the loop, a part of it
