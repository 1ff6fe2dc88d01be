"""Export of a results store as flat rows: one per robot per trial (csv, parquet, jsonl).

Trial columns come first (key, block, scenario, planner, seed, dynamics, the swept
``param.*`` values, the trial status), then the robot's scalar fields, its plan's scalar
fields as ``plan.*`` and its final position as ``final_x``/``final_y``. Lists (trajectory,
events, paths, convergence) stay in the store. A trial that errored is one row without robot.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from epso.paths import atomic_output
from epso.registry import unknown_name
from sim.sweep.store import StoredTrial, read_trials

FORMATS = ("csv", "parquet", "jsonl")


def trial_columns(t: StoredTrial) -> dict[str, Any]:
    """The per-trial part of every row of this trial."""
    s, r = t.spec, t.result or {}
    row: dict[str, Any] = {
        "key": t.key, "sweep": t.sweep, "block": s.get("block"),
        "scenario": s.get("scenario") or f"{s.get('family')}#{s.get('floor_seed')}",
        "family": s.get("family"), "floor_seed": s.get("floor_seed"), "planner": s.get("planner"),
        "seed": s.get("seed"), "dynamics": s.get("dynamics"), "avoidance": s.get("avoidance"),
        "coordination": s.get("coordination"),
    }
    row.update({f"param.{k}": v for k, v in sorted(s.get("params", {}).items())})
    row.update({f"family.{k}": v for k, v in sorted(s.get("family_params", {}).items())})
    row.update({
        "trial_status": t.status, "error": t.error, "planning_time_s": r.get("planning_time_s"),
        "wall_time_s": r.get("wall_time_s"), "sim_time_s": r.get("sim_time_s"),
        "started_at": t.started_at, "finished_at": t.finished_at, "host": t.host, "worker": t.worker,
        "git_commit": t.git_commit, "version": t.version,
    })
    return row


def robot_columns(robot: dict[str, Any], index: int) -> dict[str, Any]:
    """A robot's scalar fields, its plan's scalars as ``plan.*``, a realism trial's navigation metrics
    as ``nav.*``, its final position as two columns."""
    row: dict[str, Any] = {"robot": robot.get("name"), "robot_index": index}
    for k, v in robot.items():
        if k == "name":
            continue
        if k == "final_position" and isinstance(v, list) and len(v) == 2:
            row["final_x"], row["final_y"] = v
        elif k == "plan" and isinstance(v, dict):
            row.update({f"plan.{pk}": pv for pk, pv in v.items() if _scalar(pv) and pk != "name"})
        elif k == "navigation" and isinstance(v, dict):  # realism trials (sim.trial.nav_metrics)
            row.update({f"nav.{nk}": nv for nk, nv in v.items() if _scalar(nv)})
        elif k == "events" and isinstance(v, list):
            row["events"] = len(v)
        elif _scalar(v):
            row[k] = v
    return row


def _scalar(v: Any) -> bool:
    """True for values a flat row can hold."""
    return v is None or isinstance(v, str | int | float | bool)


def flat_rows(trials: Iterable[StoredTrial]) -> Iterator[dict[str, Any]]:
    """One dict per robot per trial (one per errored trial)."""
    for t in trials:
        base = trial_columns(t)
        robots = (t.result or {}).get("robots") or []
        if not robots:
            yield {**base, "robot": None, "robot_index": None}
        for i, robot in enumerate(robots):
            yield {**base, **robot_columns(robot, i)}


def column_order(rows: list[dict[str, Any]]) -> list[str]:
    """Every key of every row, first seen first, with the swept ``param.*``/``family.*`` columns
    right after the trial's identity (whatever block first used them)."""
    columns = list(dict.fromkeys(k for row in rows for k in row))
    swept = [c for c in columns if c.startswith(("param.", "family."))]
    rest = [c for c in columns if c not in swept]
    at = rest.index("coordination") + 1 if "coordination" in rest else len(rest)
    return [*rest[:at], *swept, *rest[at:]]


def export(store_dir: str | Path, fmt: str, out: str | Path) -> int:
    """Write the store's flat rows to ``out`` in ``fmt``; returns the number of rows."""
    if fmt not in FORMATS:
        raise unknown_name("--format", fmt, FORMATS)
    rows = list(flat_rows(read_trials(store_dir)))
    columns = column_order(rows)
    with atomic_output(out) as tmp:
        if fmt == "csv":
            with tmp.open("w", newline="", encoding="utf-8") as f:
                writer = csv.DictWriter(f, fieldnames=columns, restval="")
                writer.writeheader()
                writer.writerows(rows)
        elif fmt == "jsonl":
            with tmp.open("w", encoding="utf-8") as f:
                for row in rows:
                    f.write(json.dumps(row) + "\n")
        else:
            import pyarrow as pa
            import pyarrow.parquet as pq

            table = pa.Table.from_pylist([{c: row.get(c) for c in columns} for row in rows])
            pq.write_table(table, tmp)
    return len(rows)
