"""``epso-sim results DIR --format ompl-db -o benchmark.db``: a results store as OMPL's benchmark database.

Planner Arena (plannerarena.org, OMPL's ``plannerarena``) reads the SQLite database that OMPL's
``ompl_benchmark_statistics.py`` writes from benchmark logs; this writes the same tables and
columns directly (the schema is ompl/_benchmark_statistics.py ``readBenchmarkLog``; the views
are its ``computeViews``, run on the result). Mapping (docs/planner-arena.md):

- one ``experiments`` row per scenario (a generated floor is ``family#floor_seed``);
- one ``plannerConfigs`` row per planner and parameters (the swept ``planner.*`` values, and the
  trial settings when the store varies them: dynamics, avoidance, coordination);
- one ``runs`` row per stored trial that planned: OMPL's ``time`` (planning time), ``solved``,
  ``approximate_solution``, ``solution_length`` and ``best_cost`` (= summed planned length),
  ``solution_clearance``, ``status`` (OMPL's PlannerStatus enum), then ours as extra columns;
- ``progress`` rows from the plans' convergence: step k of K at time (k+1)/K x the planning time
  (the swarm planners do not time their steps), ``best_cost`` the robots' best fitness summed.
Written to ``benchmark.db.partial``, then renamed.
"""

from __future__ import annotations

import json
import math
import sqlite3
from collections import Counter
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from epso import __version__
from sim.sweep.store import StoredTrial, read_trials

SCHEMA = """
CREATE TABLE experiments (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512), totaltime REAL, timelimit REAL,
  memorylimit REAL, runcount INTEGER, version VARCHAR(128), hostname VARCHAR(1024), cpuinfo TEXT, date DATETIME,
  seed VARCHAR(24), setup TEXT);
CREATE TABLE plannerConfigs (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT);
CREATE TABLE enums (name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value));
CREATE TABLE runs (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER,
  FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
  FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
CREATE TABLE progress (runid INTEGER, time REAL, PRIMARY KEY (runid, time),
  FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE);
"""
"""OMPL's tables, as its readBenchmarkLog creates them; run and progress properties are added as columns."""
PLANNER_STATUS = ("Unknown status", "Invalid start", "Invalid goal", "Unrecognized goal type", "Timeout",
                  "Approximate solution", "Exact solution", "Crash", "Abort", "Infeasible")
"""ompl::base::PlannerStatus in order (the ``status`` enum of OMPL's logs)."""
EXACT, APPROXIMATE, UNKNOWN = 6, 5, 0
TRIAL_STATUSES = ("success", "collision", "timeout", "stuck", "unstable", "plan_failed")
RUN_COLUMNS = (
    ("time", "REAL"), ("solved", "BOOLEAN"), ("approximate_solution", "BOOLEAN"), ("solution_length", "REAL"),
    ("best_cost", "REAL"), ("solution_clearance", "REAL"), ("status", "ENUM"), ("seed", "INTEGER"),
    ("robots", "INTEGER"), ("dynamics", "VARCHAR(32)"), ("avoidance", "VARCHAR(32)"), ("trial_status", "ENUM"),
    ("reached", "INTEGER"), ("makespan", "REAL"), ("sum_of_travel", "REAL"), ("executed_length", "REAL"),
    ("turn_points", "INTEGER"), ("shelf_contacts", "INTEGER"), ("robot_contacts", "INTEGER"), ("energy", "REAL"),
    ("spl", "REAL"), ("barn_score", "REAL"), ("jerk_linear", "REAL"), ("jerk_angular", "REAL"),
    ("min_ttc", "REAL"), ("proximity_time", "REAL"), ("sim_time", "REAL"), ("trial_key", "VARCHAR(64)"),
)
"""OMPL's own run properties first (names as its log reader makes them: spaces to underscores), then ours
(sums or means over robots: docs/planner-arena.md)."""
PROGRESS_COLUMNS = (("iterations", "INTEGER"), ("best_cost", "REAL"))


def _scenario(t: StoredTrial) -> str:
    s = t.spec
    return str(s.get("scenario") or f"{s.get('family')}#{s.get('floor_seed')}")


def _num(v: Any) -> float | None:
    """A finite float, else None (OMPL's reader stores nan/inf as NULL)."""
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) else None


def _mean(values: Iterable[Any]) -> float | None:
    xs = [x for x in (_num(v) for v in values) if x is not None]
    return sum(xs) / len(xs) if xs else None


def _sum(values: Iterable[Any]) -> float | None:
    xs = [x for x in (_num(v) for v in values) if x is not None]
    return sum(xs) if xs else None


def run_values(t: StoredTrial) -> dict[str, Any]:
    """One trial's runs row (without experimentid/plannerid)."""
    r, s = t.result or {}, t.spec
    robots = r.get("robots") or []
    plans = [rb.get("plan") or (rb if "reached_goal" in rb else {}) for rb in robots]  # plan-only: the robot is it
    reached = [bool(p.get("reached_goal", not rb.get("status") == "plan_failed")) for p, rb in zip(plans, robots,
                                                                                                      strict=True)]
    free = [bool(p.get("collision_free", True)) for p in plans]
    length = _sum(p.get("length_m", rb.get("planned_length_m")) for p, rb in zip(plans, robots, strict=True))
    clearance = [c for c in (_num(p.get("min_clearance_m")) for p in plans) if c is not None]
    solved = bool(robots) and all(reached) and all(free)
    ttc = [x for x in (_num(rb.get("min_ttc_s")) for rb in robots) if x is not None]
    return {
        "time": _num(r.get("planning_time_s")), "solved": int(solved), "approximate_solution": int(not all(reached)),
        "solution_length": length, "best_cost": length, "solution_clearance": min(clearance) if clearance else None,
        "status": EXACT if solved else APPROXIMATE if robots else UNKNOWN, "seed": s.get("seed"),
        "robots": len(robots), "dynamics": s.get("dynamics"), "avoidance": s.get("avoidance"),
        "trial_status": TRIAL_STATUSES.index(t.status) if t.status in TRIAL_STATUSES else None,
        "reached": sum(bool(rb.get("reached")) for rb in robots), "makespan": _num(r.get("makespan_s")),
        "sum_of_travel": _num(r.get("sum_of_travel_s")), "executed_length": _sum(rb.get("executed_length_m")
                                                                                 for rb in robots),
        "turn_points": _sum(rb.get("turn_points_planned") for rb in robots),
        "shelf_contacts": _sum(rb.get("shelf_contacts") for rb in robots),
        "robot_contacts": _sum(rb.get("robot_contacts") for rb in robots),
        "energy": _sum(rb.get("energy_j") for rb in robots), "spl": _mean(rb.get("spl") for rb in robots),
        "barn_score": _mean(rb.get("barn_score") for rb in robots),
        "jerk_linear": _mean(rb.get("jerk_linear") for rb in robots),
        "jerk_angular": _mean(rb.get("jerk_angular") for rb in robots), "min_ttc": min(ttc) if ttc else None,
        "proximity_time": _sum(rb.get("proximity_time_s") for rb in robots), "sim_time": _num(r.get("sim_time_s")),
        "trial_key": t.key,
    }


def progress_rows(t: StoredTrial) -> list[tuple[float, int, float]]:
    """(time, iterations, best_cost) per convergence step: the robots' best fitness summed (a robot whose
    series is shorter keeps its last value), at (k+1)/K of the planning time."""
    r = t.result or {}
    series = [(rb.get("plan") or rb).get("convergence") or [] for rb in r.get("robots") or []]
    series = [[float(v) for v in s] for s in series if s]
    total = _num(r.get("planning_time_s"))
    if not series or total is None or total <= 0:
        return []
    K = max(len(s) for s in series)
    return [((k + 1) / K * total, k + 1, sum(s[min(k, len(s) - 1)] for s in series)) for k in range(K)]


def _config(t: StoredTrial, varied: bool) -> tuple[str, str]:
    """(name, settings) of the trial's planner configuration; settings as OMPL writes them ('k = v;' lines).
    The name carries the swept parameters: Planner Arena and OMPL's views group runs by name alone, so two
    configurations under one name would be drawn and ranked as one planner."""
    s = t.spec
    params = {k.removeprefix("planner."): v for k, v in sorted((s.get("params") or {}).items())
              if k.startswith("planner.")}
    trial = {"dynamics": s.get("dynamics"), "avoidance": s.get("avoidance"), "coordination": s.get("coordination")}
    settings = "".join(f"{k} = {json.dumps(v)}\n;" for k, v in {**params, **trial}.items())
    name = str(s.get("planner"))
    if params:
        name += " [" + ", ".join(f"{k}={json.dumps(v)}" for k, v in params.items()) + "]"
    if varied:
        name += f" ({s.get('dynamics')}, {s.get('avoidance')}" + (
            f", {s.get('coordination')})" if s.get("coordination") not in (None, "none") else ")")
    return name, settings


def _create(conn: sqlite3.Connection) -> None:
    """OMPL's tables, our run/progress columns, the two enums."""
    conn.executescript(SCHEMA)
    for name, kind in RUN_COLUMNS:
        conn.execute(f"ALTER TABLE runs ADD {name} {kind}")
    for name, kind in PROGRESS_COLUMNS:
        conn.execute(f"ALTER TABLE progress ADD {name} {kind}")
    conn.executemany("INSERT INTO enums VALUES (?,?,?)",
                     [("status", i, d) for i, d in enumerate(PLANNER_STATUS)]
                     + [("trial_status", i, d) for i, d in enumerate(TRIAL_STATUSES)])


def _experiment(conn: sqlite3.Connection, name: str, trials: list[StoredTrial], varied: bool) -> int:
    """One experiments row for a scenario's trials."""
    times = [(t.started_at, t.finished_at) for t in trials if t.started_at and t.finished_at]
    total = sum(b - a for a, b in times) if times else None
    host = next((t.host for t in trials if t.host), None)
    date = min((a for a, _ in times), default=None)
    seeds = sorted({str(t.spec.get("seed")) for t in trials})
    runcount = max(Counter(_config(t, varied) for t in trials).values())  # OMPL's: runs per planner configuration
    cur = conn.execute(
        "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, runcount, version, hostname, cpuinfo, "
        "date, seed, setup) VALUES (?,?,?,?,?,?,?,?,datetime(?, 'unixepoch'),?,?)",
        (name, total, None, None, runcount, f"epso-sim {__version__}", host, None, date, ",".join(seeds),
         json.dumps({"sweep": trials[0].sweep, "scenario": name}, sort_keys=True)))
    return int(cur.lastrowid)


def export_ompl_db(source: str | Path, output: str | Path, **_: Any) -> str:
    """Write the store in ``source`` as Planner Arena's database ``output`` (atomically); a summary line."""
    trials = [t for t in read_trials(source) if t.result]
    out = Path(output)
    tmp = out.with_name(f".{out.name}.partial")
    tmp.unlink(missing_ok=True)
    variants = {(t.spec.get("dynamics"), t.spec.get("avoidance"), t.spec.get("coordination")) for t in trials}
    conn = sqlite3.connect(tmp)
    try:
        conn.execute("PRAGMA foreign_keys = ON")
        _create(conn)
        configs: dict[tuple[str, str], int] = {}
        by_scenario: dict[str, list[StoredTrial]] = {}
        for t in trials:
            by_scenario.setdefault(_scenario(t), []).append(t)
        columns = ["experimentid", "plannerid", *(c for c, _ in RUN_COLUMNS)]
        insert = f"INSERT INTO runs ({', '.join(columns)}) VALUES ({', '.join('?' * len(columns))})"
        n_progress = 0
        for name, group in by_scenario.items():
            eid = _experiment(conn, name, group, len(variants) > 1)
            for t in group:
                cfg = _config(t, len(variants) > 1)
                if cfg not in configs:
                    configs[cfg] = int(conn.execute("INSERT INTO plannerConfigs (name, settings) VALUES (?, ?)",
                                                    cfg).lastrowid)
                values = run_values(t)
                rid = conn.execute(insert, [eid, configs[cfg], *(values[c] for c, _ in RUN_COLUMNS)]).lastrowid
                rows = progress_rows(t)
                conn.executemany("INSERT INTO progress (runid, time, iterations, best_cost) VALUES (?,?,?,?)",
                                 [(rid, *row) for row in rows])
                n_progress += len(rows)
        conn.commit()
    finally:
        conn.close()
    _views(tmp)
    tmp.replace(out)
    return (f"wrote {out}: {len(by_scenario)} experiments, {len(configs)} planner configs, {len(trials)} runs, "
            f"{n_progress} progress rows")


def _views(db: Path) -> None:
    """OMPL's own views (bestPlannerConfigs, bestPlannerConfigsPerExperiment), by OMPL's computeViews."""
    from ompl.tools import computeViews

    computeViews(str(db), False)
