"""Every result records the dependency versions it ran on; mixed stores and off-lock installs are said.

Results move by ulps when mujoco, numpy, numba, scipy or ompl change (issue 20), so result.json,
the plan JSON, the store's rows and the report carry the versions (epso.versions), the report
warns when a store mixes sets and ``reproduce`` warns when the installed set is not the lock's.
"""

from __future__ import annotations

import json
import sqlite3
from importlib import metadata

from report_store import spec, write_store
from sweeputil import block, write_sweep

from epso.versions import RESULT_DEPENDENCIES, dependency_versions, lock_differences, read_lock
from sim.cli import main
from sim.sweep.executor import ExecutorOptions
from sim.sweep.expand import expand
from sim.sweep.runner import run_sweep
from sim.sweep.schema import load_sweep
from sim.sweep.store import read_trials

EASY = "thesis-env1"


def test_versions_name_the_installed_distributions() -> None:
    v = dependency_versions()
    assert set(RESULT_DEPENDENCIES) <= set(v) and {"python", "epso-sim"} <= set(v)
    for name in RESULT_DEPENDENCIES:
        assert v[name] == metadata.version(name)


def test_result_and_plan_json_carry_the_versions(tmp_path, capsys) -> None:
    out = tmp_path / "run"
    assert main(["trial", EASY, "--planner", "epso-safe", "--seed", "0", "--dynamics", "kinematic",
                 "--out", str(out)]) == 0
    result = json.loads((out / "result.json").read_text())
    assert result["versions"] == dependency_versions()
    capsys.readouterr()
    assert main(["plan", EASY, "--planner", "mpso", "--seed", "0", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["versions"] == dependency_versions()


def test_store_rows_record_the_worker_versions(tmp_path) -> None:
    path = write_sweep(tmp_path, block(planners="[mpso]", seeds=1, dynamics="[kinematic, plan]"))
    run_sweep(expand(load_sweep(path)), tmp_path / "out", sweep_name="v", options=ExecutorOptions(workers=1),
              progress=False)
    rows = read_trials(tmp_path / "out")
    assert len(rows) == 2
    for row in rows:
        assert row.versions == dependency_versions() == row.result["versions"]


def test_report_warns_when_a_store_mixes_versions(tmp_path) -> None:
    from sim.report.write import write_report

    result = {"schema": 1, "scenario": "s", "planner": "mpso", "seed": 0, "dynamics": "plan", "status": "success",
              "robots": [], "parameters": {}}
    rows = [(spec("s", "mpso", seed), "success", result) for seed in (0, 1)]
    same = write_store(tmp_path / "same", rows)
    text = write_report(same, figures=False).read_text()
    assert "Dependencies: not recorded." in text and "mixes dependency versions" not in text

    mixed = write_store(tmp_path / "mixed", rows)
    with sqlite3.connect(mixed / "results.sqlite") as conn:
        conn.execute("UPDATE trials SET versions = ? WHERE rowid = 1", (json.dumps(dependency_versions()),))
        conn.execute("UPDATE trials SET versions = ? WHERE rowid = 2",
                     (json.dumps({**dependency_versions(), "numpy": "0.0.1"}),))
    text = write_report(mixed, figures=False).read_text()
    assert "**Warning: the store mixes dependency versions**" in text
    assert "numpy 0.0.1" in text and f"numpy {dependency_versions()['numpy']}" in text


def test_lock_differences_name_each_package_off_the_lock(tmp_path, capsys) -> None:
    from sim.cli.reproduce import warn_if_off_lock

    v = dependency_versions()
    lock = tmp_path / "requirements.lock"
    lock.write_text("# made by a test\n" + "".join(f"{n}=={v[n]}\n    # via x\n" for n in RESULT_DEPENDENCIES))
    assert read_lock(lock)["numpy"] == v["numpy"] and lock_differences(lock) == []
    warn_if_off_lock(lock)
    assert capsys.readouterr().err == ""
    lock.write_text(lock.read_text().replace(f"numpy=={v['numpy']}", "numpy==1.0.0"))
    assert lock_differences(lock) == [f"numpy {v['numpy']} (lock 1.0.0)"]
    warn_if_off_lock(lock)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "numpy" in err and "lock 1.0.0" in err
    assert lock_differences(tmp_path / "absent.lock") is None


def test_the_shipped_lock_pins_every_result_dependency() -> None:
    from epso.versions import LOCK_FILE

    pins = read_lock(LOCK_FILE)
    assert set(RESULT_DEPENDENCIES) <= set(pins)
    assert all(pins[n].count(".") >= 1 for n in RESULT_DEPENDENCIES)
