"""`results --format ompl-db`: Planner Arena's database, checked against the schema and the views of
OMPL's own benchmark-statistics code (ompl.tools), on a store of real trials."""

from __future__ import annotations

import sqlite3

import pytest
from report_store import run_result, spec, write_store

from sim.cli import main

tools = pytest.importorskip("ompl.tools")


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """Real kinematic trials: thesis-env1 x {mpso, epso} x seeds {0, 1}, one of them also under another
    avoidance, and an errored trial (no result: not a run)."""
    d = tmp_path_factory.mktemp("ompl")
    rows = []
    for planner in ("mpso", "epso"):
        for seed in (0, 1):
            rows.append((spec("thesis-env1", planner, seed), "x", run_result("thesis-env1", planner, seed)))
    rows = [(s, r["status"], r) for s, _, r in rows]
    errored = {**spec("thesis-env1", "epso", 2), "avoidance": "none"}
    rows.append((errored, "error", None))
    return write_store(d, rows), rows


def _columns(conn: sqlite3.Connection, table: str) -> dict[str, tuple[str, int]]:
    return {r[1]: (r[2], r[5]) for r in conn.execute(f"PRAGMA table_info({table})")}


def test_the_database_has_ompls_tables_columns_and_views(store, tmp_path) -> None:
    d, rows = store
    db = tmp_path / "benchmark.db"
    assert main(["results", str(d), "--format", "ompl-db", "-o", str(db)]) == 0
    ref = tmp_path / "ompl.db"
    tools.readBenchmarkLog(str(ref), [], False)  # OMPL's reader creates its (empty) schema
    ours, theirs = sqlite3.connect(db), sqlite3.connect(ref)
    for table in ("experiments", "plannerConfigs", "enums", "runs", "progress"):
        want, got = _columns(theirs, table), _columns(ours, table)
        assert {k: got.get(k) for k in want} == want, table
    views = {r[0] for r in ours.execute("SELECT name FROM sqlite_master WHERE type='view'")}
    assert views == {"bestPlannerConfigs", "bestPlannerConfigsPerExperiment"}
    tools.computeViews(str(db), False)  # OMPL's own queries run on it (again)
    best = ours.execute("SELECT plannerid, avg_solved, avg_total_time FROM bestPlannerConfigs").fetchall()
    assert len(best) == 2 and all(0.0 <= s <= 1.0 and t > 0 for _, s, t in best)
    import shutil
    import subprocess

    if shutil.which("sqlite3"):  # the sqlite3 shell too (Debian's sqlite3 package)
        out = subprocess.run(["sqlite3", str(db), "PRAGMA integrity_check; SELECT COUNT(*) FROM runs;"],
                             capture_output=True, text=True, check=True).stdout.split()
        assert out == ["ok", "4"]


def test_one_experiment_per_scenario_one_run_per_planning_trial(store, tmp_path) -> None:
    d, rows = store
    db = tmp_path / "b.db"
    assert main(["results", str(d), "--format", "ompl-db", "-o", str(db)]) == 0
    c = sqlite3.connect(db)
    assert c.execute("SELECT name, runcount FROM experiments").fetchall() == [("thesis-env1", 2)]  # per config
    assert sorted(r[0] for r in c.execute("SELECT name FROM plannerConfigs")) == ["epso", "mpso"]
    runs = c.execute("SELECT p.name, r.seed, r.time, r.solved, r.solution_length, r.spl, r.trial_status, r.id "
                     "FROM runs r JOIN plannerConfigs p ON p.id = r.plannerid ORDER BY r.id").fetchall()
    assert len(runs) == 4
    statuses = [d for (d,) in c.execute("SELECT description FROM enums WHERE name='trial_status' ORDER BY value")]
    for (name, seed, time, solved, length, spl, status, rid), (s, _, r) in zip(runs, rows, strict=False):
        assert (name, seed) == (s["planner"], s["seed"])
        assert time == pytest.approx(r["planning_time_s"])
        assert solved == all(rb["plan"]["reached_goal"] and rb["plan"]["collision_free"] for rb in r["robots"])
        assert length == pytest.approx(sum(rb["plan"]["length_m"] for rb in r["robots"]))
        assert spl == pytest.approx(sum(rb["spl"] for rb in r["robots"]) / len(r["robots"]))
        assert statuses[status] == r["status"]
        steps = max(len(rb["plan"]["convergence"]) for rb in r["robots"])
        prog = c.execute("SELECT time, iterations FROM progress WHERE runid=? ORDER BY time", (rid,)).fetchall()
        assert len(prog) == steps and prog[-1] == (pytest.approx(r["planning_time_s"]), steps)


def test_each_planner_configuration_has_its_own_name(tmp_path) -> None:
    """Planner Arena draws and OMPL's views rank runs by plannerConfigs.name alone: one planner at two swarm
    sizes (a parameter study) is two names carrying the parameter, each ranked on its own, each with its runs."""
    rows = [(spec("thesis-env1", "epso", seed, params={"planner.swarm_size": n}), "x",
             run_result("thesis-env1", "epso", seed, swarm_size=n)) for n in (10, 20) for seed in (0, 1)]
    rows = [(s, r["status"], r) for s, _, r in rows]
    db = tmp_path / "b.db"
    assert main(["results", str(write_store(tmp_path / "s", rows)), "--format", "ompl-db", "-o", str(db)]) == 0
    c = sqlite3.connect(db)
    configs = c.execute("SELECT name, settings FROM plannerConfigs ORDER BY name").fetchall()
    assert configs == [("epso [swarm_size=10]", 'swarm_size = 10\n;dynamics = "kinematic"\n;avoidance = "yield"\n;'
                        'coordination = "none"\n;'),
                       ("epso [swarm_size=20]", 'swarm_size = 20\n;dynamics = "kinematic"\n;avoidance = "yield"\n;'
                        'coordination = "none"\n;')]
    best = c.execute("SELECT p.name FROM bestPlannerConfigs b JOIN plannerConfigs p ON p.id = b.plannerid").fetchall()
    assert sorted(n for (n,) in best) == ["epso [swarm_size=10]", "epso [swarm_size=20]"]
    per = c.execute("SELECT p.name, COUNT(*), SUM(r.time) FROM runs r JOIN plannerConfigs p ON p.id = r.plannerid "
                    "GROUP BY p.name ORDER BY p.name").fetchall()
    for (name, n, time), size in zip(per, (10, 20), strict=True):
        want = sum(r["planning_time_s"] for s, _, r in rows if s["params"]["planner.swarm_size"] == size)
        assert name == f"epso [swarm_size={size}]" and n == 2 and time == pytest.approx(want)
    assert c.execute("SELECT runcount FROM experiments").fetchall() == [(2,)]


def test_planner_arena_loads_it_and_draws_its_plots(store, tmp_path) -> None:
    """Planner Arena itself (pip plannerarena, OMPL's Python Shiny app; not in an extra: install it by hand)
    reads the file as its app does and draws the overall-performance plots: a box plot of a run column, the
    bar chart of OMPL's status enum."""
    import warnings

    with warnings.catch_warnings():  # shiny 1.8 imports opentelemetry._logs, deprecated in opentelemetry 1.46
        warnings.simplefilter("ignore", DeprecationWarning)
        arena = pytest.importorskip("plannerarena.database")
        from plannerarena.performance import boxplot, enums_plot

    d, rows = store
    db = tmp_path / "benchmark.db"
    assert main(["results", str(d), "--format", "ompl-db", "-o", str(db)]) == 0
    data = arena.load_database(db)
    assert data["problem_names"] == ["thesis-env1"] and data["parameters"] == []
    assert {"time", "solved", "solution length", "spl", "jerk linear", "min ttc"} <= set(data["attributes"])
    runs = data["runs"]
    assert runs.height == 4 and sorted(set(runs["planner"].cast(str))) == ["epso", "mpso"]
    assert sorted(runs["spl"].to_list()) == pytest.approx(sorted(
        sum(rb["spl"] for rb in r["robots"]) / len(r["robots"]) for _, _, r in rows if r))
    status = data["enums"].filter(data["enums"]["name"] == "status")
    for plot in (boxplot(runs, "time", "", "o", False), boxplot(runs, "spl", "", "o", False),
                 enums_plot(runs, status, "")):
        plot.draw()  # plotnine builds the figure: every column and join it needs is there
    assert data["progress"].join(runs, left_on="runid", right_on="id").height == data["progress"].height > 0


def test_bad_outputs_are_one_line(store, tmp_path, capsys) -> None:
    d, _ = store
    assert main(["results", str(d), "--format", "ompl-db", "-o", "-"]) == 2
    assert main(["results", str(d), "--format", "ompl-db", "-o", str(tmp_path / "b.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["error: --output: ompl-db is an SQLite file; name one (e.g. -o benchmark.db)",
                   f"error: --output: {tmp_path / 'b.csv'}: must end in .db or .sqlite"]
