"""Sweep files, keys, the store and export, in process (real SQLite, real trials on a tiny floor)."""

from __future__ import annotations

import json
import sqlite3

import pyarrow.parquet as pq
import pytest
from sweeputil import block, write_sweep

from epso.errors import InputError
from sim.cli import main
from sim.sweep.executor import ExecutorOptions
from sim.sweep.expand import expand, trial_key
from sim.sweep.runner import run_sweep
from sim.sweep.schema import load_sweep
from sim.sweep.store import insert_trial, open_store, read_meta, read_trials

BAD = [
    ("name: x\nblocks: [{name: a, scenarios: [thesis-env1], planners: [mpso], seeds: 1, colour: red}]",
     "blocks[0].colour: unknown key"),
    ("name: x\nblocks: [{name: a, scenarios: [thesis-env1], planners: [nope], seeds: 1}]",
     "blocks[0].planners[0]: must be one of "),
    ("name: x\nblocks: [{name: a, scenarios: [thesis-env1], planners: [mpso], seeds: 0}]",
     "blocks[0].seeds.count"),
    ("name: x\nblocks: [{name: a, scenarios: [no-such-floor], planners: [mpso], seeds: 1}]",
     "blocks[0].scenarios[0]"),
    ("name: x\nblocks: [{name: a, scenarios: [thesis-env1], planners: [mpso], seeds: 1, dynamics: [warp]}]",
     "blocks[0].dynamics[0]: must be one of mujoco, kinematic, "),
    ("name: x\nblocks: [{name: a, scenarios: [thesis-env1], planners: [mpso], seeds: 1, "
     "grid: {planner.swarm_size: [0]}}]", "blocks[0].grid.planner.swarm_size[0]: planner mpso: must be between"),
    ("name: x\nblocks: [{name: a, scenarios: [thesis-env1], planners: [mpso], seeds: 1, "
     "params: {trial.speed: 2}}]", "blocks[0].params.trial.speed: unknown parameter"),
    ("name: x\nblocks: [{name: a, scenarios: [thesis-env1], planners: [mpso], seeds: 1, avoidance: [push]}]",
     "blocks[0].avoidance[0]: must be one of yield, thesis, none, orca"),
    ("name: x\nblocks: [{name: a, scenarios: [thesis-env1], planners: [mpso], seeds: 1, record: some}]",
     "blocks[0].record"),
    ("name: x\nblocks: [{name: a, planners: [mpso], seeds: 1}]", "blocks[0].scenarios: give at least one"),
    ("name: x\nblocks: [{name: a, scenarios: [thesis-env1], planners: [mpso], seeds: 1}, "
     "{name: a, scenarios: [thesis-env1], planners: [epso], seeds: 1}]", "blocks[1].name: duplicate block name"),
    ("name: Bad Name\nblocks: []", "name: String should match pattern"),
    ("name: x\nblocks: [{name: a, scenarios: [thesis-env1], planners: [mpso], seeds: 1}\n", "malformed YAML"),
    ("- just\n- a list\n", "expected a mapping"),
    ("name: x\ninclude: [missing.yaml]\nblocks: []", "include[0]: sweep file not found"),
]


@pytest.mark.parametrize(("text", "message"), BAD)
def test_bad_sweep_file_is_one_error_line_and_exit_2(tmp_path, capsys, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    code = main(["sweep", str(path), "--out", str(tmp_path / "out"), "--dry-run"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"error: {path}: "), err
    assert message in err
    assert "Traceback" not in err and not (tmp_path / "out").exists()


def test_dry_run_counts_and_lists_trials(tmp_path, capsys):
    path = write_sweep(tmp_path, block(planners="[mpso, epso]", seeds=3, dynamics="[kinematic, mujoco]",
                                       extra="    grid: {planner.bezier_points: [50, 100]}\n"))
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "tiny-sweep: 24 trials in 1 block(s)" in out  # 2 planners x 2 points x 3 seeds x 2 dynamics
    assert out.count("main: ") == 8 and not (tmp_path / "out").exists()


def test_keys_are_stable_and_change_with_what_decides_the_result(tmp_path):
    path = write_sweep(tmp_path, block(seeds=2))
    keys = [t.key for t in expand(load_sweep(path))]
    assert keys == [t.key for t in expand(load_sweep(path))] and len(set(keys)) == 2
    spec = dict(expand(load_sweep(path))[0].spec)
    assert trial_key(spec, "abc") != trial_key(spec, "abd")  # the scenario file's text
    assert trial_key(spec, "abc", "0.1.0") != trial_key(spec, "abc", "0.2.0")  # the project version
    assert trial_key({**spec, "seed": 7}, "abc") != trial_key(spec, "abc")
    (tmp_path / "tiny.yaml").write_text((tmp_path / "tiny.yaml").read_text().replace("[27, 16]", "[27, 15]"))
    assert set(keys).isdisjoint(t.key for t in expand(load_sweep(path)))


def test_thesis_sweep_has_the_comparison_and_the_parameter_studies():
    sweep = load_sweep("models/sweeps/thesis.yaml").with_runs(5)
    trials = expand(sweep)
    by_block = {b.name: sum(t.spec["block"] == b.name for t in trials) for b in sweep.blocks}
    planners = len(sweep.blocks[0].planners)
    assert by_block == {"comparison": 3 * planners * 5 * 3, "swarm-size": 25, "bezier-points": 25,
                        "coefficients": 25}  # Table 4.3's four constant settings and the linear schedules
    c = [t.spec for t in trials if t.spec["block"] == "coefficients"]
    assert {(s["params"].get("planner.c1_start"), s["params"].get("planner.w_start")) for s in c} == {
        (2.0, 0.4), (2.0, 1.2), (0.0, 0.4), (0.0, 1.2), (None, None)}
    assert sum(s["params"]["planner.constant_coefficients"] is False for s in c) == 5


def test_reproduce_runs_every_reading_under_both_designs():
    from epso.planners.readings import DEFAULT_READING, READINGS
    from sim.sweep.reproduce import thesis_sweep

    blocks = {b.name: b for b in thesis_sweep(2).blocks}
    assert blocks["comparison-independent"].params == {"planner.swarm_stream": "own"}
    for name in READINGS.names():
        if name == DEFAULT_READING:
            continue
        shared, own = blocks[f"reading-{name}"], blocks[f"reading-{name}-independent"]
        assert shared.params == {f"planner.{k}": v for k, v in READINGS.get(name).items()}
        assert own.params == {**shared.params, "planner.swarm_stream": "own"}
        assert shared.planners == ["mpso", "epso"] and shared.dynamics == ["plan", "kinematic"]
    assert {b.name for b in thesis_sweep(2, readings=False).blocks} == {
        "comparison", "swarm-size", "bezier-points", "coefficients", "comparison-independent"}


def test_store_rejects_a_duplicate_key_and_keeps_rows_whole(tmp_path):
    conn = open_store(tmp_path, create=True)
    row = {"key": "k", "sweep": "s", "spec": "{}", "status": "success", "result": "{}"}
    insert_trial(conn, row)
    with pytest.raises(sqlite3.IntegrityError):
        insert_trial(conn, {**row, "status": "error"})
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    conn.close()
    (t,) = read_trials(tmp_path)
    assert (t.key, t.status, t.result) == ("k", "success", {})


def test_sweep_stores_errors_and_exports_one_row_per_robot(tmp_path):
    path = write_sweep(tmp_path, block(planners="[mpso]", seeds=2, dynamics="[kinematic, plan]"))
    trials = expand(load_sweep(path))
    # a trial that raises: an unknown avoidance mode reaches run_trial (the sweep file check is bypassed)
    broken = trials[0].__class__(trials[0].key[::-1], {**trials[0].spec, "avoidance": "bogus"},
                                 trials[0].scenario_text)
    summary = run_sweep([*trials, broken], tmp_path / "out", sweep_name="tiny-sweep",
                        options=ExecutorOptions(workers=1), progress=False)
    assert (summary.total, summary.stored, summary.errors) == (5, 5, 1)
    rows = {t.key: t for t in read_trials(tmp_path / "out")}
    assert rows[broken.key].status == "error" and rows[broken.key].result is None
    assert "avoidance" in rows[broken.key].error and "\n" not in rows[broken.key].error
    again = run_sweep([*trials, broken], tmp_path / "out", sweep_name="tiny-sweep",
                      options=ExecutorOptions(workers=1), progress=False, retry_errors=True)
    assert (again.already, again.stored, again.errors) == (4, 1, 1)  # only the error row ran again
    conn = open_store(tmp_path / "out")
    meta = read_meta(conn)
    conn.close()
    assert meta["sweep"] == "tiny-sweep" and float(meta["created_at"]) <= float(meta.get("last_run_at", "inf"))
    plan_only = [t for t in rows.values() if t.spec["dynamics"] == "plan"]
    assert len(plan_only) == 2 and all(r["plan"]["length_m"] > 20 for t in plan_only for r in t.result["robots"])
    for fmt in ("csv", "jsonl", "parquet"):
        out = tmp_path / f"rows.{fmt}"
        assert main(["results", str(tmp_path / "out"), "--format", fmt, "-o", str(out)]) == 0
    lines = (tmp_path / "rows.jsonl").read_text().splitlines()
    assert len(lines) == 4 * 2 + 1  # two robots per stored trial, one row for the error
    first = json.loads(lines[0])
    wanted = {"key", "block", "planner", "seed", "dynamics", "robot", "trial_status", "param.planner.swarm_size"}
    assert wanted <= set(first)
    table = pq.read_table(tmp_path / "rows.parquet")
    assert table.num_rows == 9 and sorted(set(table.column("robot").to_pylist()) - {None}) == ["r1", "r2"]
    assert (tmp_path / "rows.csv").read_text().count("\n") == 10


def test_record_failures_keeps_recordings_of_failed_trials_only(tmp_path):
    path = write_sweep(tmp_path, block(planners="[epso, mpso-tuned]", seeds=1, extra="    record: failures\n"))
    out = tmp_path / "out"
    run_sweep(expand(load_sweep(path)), out, sweep_name="tiny-sweep",
              options=ExecutorOptions(workers=1, record_dir=str(out / "recordings")), progress=False)
    rows = read_trials(out)
    failed = {t.key[:16] for t in rows if t.status != "success"}
    assert len(failed) == 1 and {t.spec["planner"] for t in rows if t.status == "success"} == {"mpso-tuned"}
    assert {p.stem for p in (out / "recordings").glob("*.rrd")} == failed


def test_generated_floors_run_from_family_and_floor_seed(tmp_path):
    path = tmp_path / "gen.yaml"
    path.write_text("name: gen\nblocks:\n  - name: floors\n    families: [{family: clutter, floor_seeds: 2, "
                    "params: {robots: 2}}]\n    planners: [mpso]\n    seeds: 1\n    dynamics: [plan]\n")
    trials = expand(load_sweep(path))
    assert [(t.spec["family"], t.spec["floor_seed"], t.spec["scenario"]) for t in trials] == [
        ("clutter", 0, None), ("clutter", 1, None)]
    run_sweep(trials, tmp_path / "out", sweep_name="gen", options=ExecutorOptions(workers=1), progress=False)
    rows = read_trials(tmp_path / "out")
    assert sorted(t.result["scenario"] for t in rows) == ["clutter-0", "clutter-1"]
    assert all(len(t.result["robots"]) == 2 for t in rows)
    bad = tmp_path / "bad.yaml"
    bad.write_text(path.read_text().replace("robots: 2", "robots: 2, colour: 3"))
    with pytest.raises(InputError, match=r"blocks\[0\]\.families\[0\]\.params: clutter: colour"):
        load_sweep(bad)


def test_reproduce_dry_run_lists_the_thesis_study(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path / "out"), "--runs", "2", "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "sweep thesis:" in out and "swarm-size                10 trials" in out
    assert main(["reproduce", "--out", str(tmp_path / "out"), "--runs", "0"]) == 2
    assert "--runs" in capsys.readouterr().err


def test_worker_scaling_reports_throughput_per_worker_count(tmp_path):
    from sim.bench.scaling import worker_scaling

    trials = expand(load_sweep(write_sweep(tmp_path, block(seeds=4, dynamics="[plan]"))))
    rows = worker_scaling(trials, (1, 2))
    assert [(r.workers, r.trials) for r in rows] == [(1, 4), (2, 4)]
    assert rows[0].speedup == 1.0 and rows[1].speedup == pytest.approx(rows[0].wall_s / rows[1].wall_s)
    assert all(r.trials_per_s > 0 and r.cpu_s > 0 for r in rows)


def test_an_executor_that_does_not_start_writes_no_store(tmp_path):
    trials = expand(load_sweep(write_sweep(tmp_path, block(seeds=1, dynamics="[plan]"))))
    with pytest.raises(InputError, match=r"^--executor: must be one of local, ray \(got 'nope'\)$"):
        run_sweep(trials, tmp_path / "out", sweep_name="tiny-sweep", executor="nope",
                  options=ExecutorOptions(workers=1), progress=False)
    assert not (tmp_path / "out").exists()


def test_off_a_terminal_a_long_sweep_prints_a_line_per_tenth(tmp_path, capsys, monkeypatch):
    """No tqdm bar off a terminal, but a sweep that has run LINES_AFTER_S says how far it is (a 14-min
    sweep's log was empty until its summary line); a short one prints nothing."""
    import sim.sweep.runner as runner

    path = write_sweep(tmp_path, block(planners="[mpso, epso]", seeds=2, dynamics="[plan]"))
    trials = expand(load_sweep(path))
    run_sweep(trials, tmp_path / "quiet", sweep_name="s", options=ExecutorOptions(workers=1))
    assert "sweep:" not in capsys.readouterr().err  # under 30 s: as before
    monkeypatch.setattr(runner, "LINES_AFTER_S", 0.0)
    run_sweep(trials, tmp_path / "out", sweep_name="s", options=ExecutorOptions(workers=1))
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("sweep:")]
    assert len(lines) == len(trials) == 4  # each trial is a tenth or more of four
    assert lines[0].startswith("sweep: 1/4 trials (25 %)") and lines[-1].startswith("sweep: 4/4 trials (100 %)")
    fails = sum(t.status != "success" for t in read_trials(tmp_path / "out"))
    assert lines[-1].endswith(f"s elapsed, failures {fails}, errors 0")  # the bar's counts, in words
