"""Sweeps with real worker processes, real signals and a real Ray: same results every way,
nothing lost or doubled after SIGKILL + --resume, a clean stop on SIGTERM."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import time
from pathlib import Path

import pytest
from sweeputil import LONG_SCENARIO, block, start_cli, write_sweep

from sim.cli import main
from sim.sweep.executor import ExecutorOptions
from sim.sweep.expand import expand
from sim.sweep.runner import run_sweep
from sim.sweep.schema import load_sweep
from sim.sweep.store import read_trials

TIMING = ("wall_time_s", "planning_time_s", "setup_time_s")


def _same(result: dict) -> dict:
    """A result without its wall-clock fields (they differ run to run)."""
    return {k: v for k, v in result.items() if k not in TIMING}


def _by_spec(store: Path) -> dict[tuple, dict]:
    return {(t.spec["seed"], t.spec["dynamics"]): _same(t.result) for t in read_trials(store)}


@pytest.fixture(scope="module")
def two_seeds(tmp_path_factory):
    """A 2-seed sweep on the tiny floor (kinematic and MuJoCo) and each trial run one by one by `trial`."""
    tmp = tmp_path_factory.mktemp("two-seeds")
    path = write_sweep(tmp, block(planners="[mpso-tuned]", seeds=2, dynamics="[kinematic, mujoco]"))
    reference = {}
    for seed in (0, 1):
        for dynamics in ("kinematic", "mujoco"):
            out = tmp / f"trial-{seed}-{dynamics}"
            main(["trial", str(tmp / "tiny.yaml"), "--planner", "mpso-tuned", "--seed", str(seed),
                  "--dynamics", dynamics, "--time-limit", "60", "--param", "swarm_size=20", "--out", str(out)])
            reference[(seed, dynamics)] = _same(json.loads((out / "result.json").read_text()))
    return expand(load_sweep(path)), reference, tmp


@pytest.mark.parametrize("workers", [1, 2])
def test_local_executor_gives_the_results_of_trial_one_by_one(two_seeds, workers):
    trials, reference, tmp = two_seeds
    summary = run_sweep(trials, tmp / f"local-{workers}", sweep_name="tiny-sweep",
                        options=ExecutorOptions(workers=workers), progress=False)
    assert summary.complete and summary.stored == 4
    got = _by_spec(tmp / f"local-{workers}")
    assert got == reference
    assert {r["status"] for r in reference.values()} == {"success"}
    if workers == 2:
        assert len({t.worker for t in read_trials(tmp / "local-2")}) == 2


@pytest.mark.slow
def test_ray_executor_on_a_local_ray_gives_the_same_results(two_seeds):
    trials, reference, tmp = two_seeds
    summary = run_sweep(trials, tmp / "ray", sweep_name="tiny-sweep", executor="ray",
                        options=ExecutorOptions(workers=2), progress=False)
    assert summary.complete and summary.stored == 4
    assert _by_spec(tmp / "ray") == reference


def _rows(store: Path) -> int:
    try:
        with sqlite3.connect(f"file:{store}?mode=ro", uri=True) as conn:
            return conn.execute("SELECT count(*) FROM trials").fetchone()[0]
    except sqlite3.OperationalError:
        return 0


def _wait_rows(store: Path, n: int, proc, timeout: float = 60.0) -> int:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        rows = _rows(store)
        if rows >= n:
            return rows
        time.sleep(0.05)
    raise AssertionError(f"store never reached {n} rows (sweep exit {proc.poll()})")


def test_sigkill_mid_sweep_then_resume_stores_every_trial_exactly_once(tmp_path):
    path = write_sweep(tmp_path, block(planners="[mpso-tuned]", seeds=10))
    out = tmp_path / "out"
    proc = start_cli("sweep", str(path), "--out", str(out), "--workers", "2")
    _wait_rows(out / "results.sqlite", 2, proc)
    os.killpg(proc.pid, signal.SIGKILL)  # the driver and its workers, mid-run
    proc.communicate(timeout=30)  # reaps it and closes the pipes (ResourceWarning is an error)
    with sqlite3.connect(out / "results.sqlite") as conn:
        assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    before = {t.key: t.finished_at for t in read_trials(out)}
    assert 2 <= len(before) < 10
    resumed = start_cli("sweep", str(path), "--out", str(out), "--workers", "2", "--resume")
    stdout, stderr = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, stderr
    assert f"{10 - len(before)} run now, {len(before)} already stored" in stdout
    rows = read_trials(out)
    keys = [t.key for t in rows]
    assert sorted(keys) == sorted(t.key for t in expand(load_sweep(path))) and len(set(keys)) == 10
    assert all(t.status == "success" and t.result["robots"][0]["reached"] for t in rows)
    assert {t.key: t.finished_at for t in rows if t.key in before} == before  # resume did not rerun them


def test_sigterm_stops_after_the_trials_in_flight_and_prints_the_resume_command(tmp_path):
    path = write_sweep(tmp_path, block(planners="[mpso-tuned]", seeds=10))
    out = tmp_path / "out"
    proc = start_cli("sweep", str(path), "--out", str(out), "--workers", "1")
    _wait_rows(out / "results.sqlite", 1, proc)
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 143, stderr
    assert "SIGTERM: stopping after the trials in flight (again to stop at once)" in stderr
    stored = read_trials(out)
    assert 1 <= len(stored) < 10 and all(t.result["status"] == t.status for t in stored)
    assert f"stopped by SIGTERM: {len(stored)} of 10 trials stored; resume with: epso-sim sweep {path} " \
           f"--out {out} --workers 1 --resume" in stderr
    assert "Traceback" not in stderr


def test_a_second_signal_stops_at_once(tmp_path):
    path = write_sweep(tmp_path, block(planners="[mpso-tuned]", seeds=10, dynamics="[mujoco]"),
                       scenario_text=LONG_SCENARIO)
    out = tmp_path / "out"
    proc = start_cli("sweep", str(path), "--out", str(out), "--workers", "1")
    _wait_rows(out / "results.sqlite", 1, proc)
    stored = len(read_trials(out))  # the next trial has just started: it runs for seconds
    proc.send_signal(signal.SIGINT)
    seen = ""
    while "again to stop at once" not in seen:  # the first signal was taken before the second is sent
        line = proc.stderr.readline()
        assert line, f"the sweep ended before taking the first signal: {seen}"
        seen += line
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    stderr = seen + stderr
    assert proc.returncode == 130, stderr
    assert len(read_trials(out)) == stored  # at once: the trial in flight was abandoned, not waited for
    assert "stopped by SIGINT" in stderr and "--resume" in stderr
    assert all(t.result is not None for t in read_trials(out))
