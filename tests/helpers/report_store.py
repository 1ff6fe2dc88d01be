"""Build real results stores for the report's tests: run short kinematic trials, store the rows.

The rows go in through the sweep's own store writer (sim.sweep.store): a real SQLite file in
WAL mode with the ``trials`` and ``meta`` tables. Results get the per-robot ``plan`` and
``trajectory`` fields of the trial-result contract when ``with_plan`` is set, so both stores
with and without them are tested.
"""

from __future__ import annotations

import copy
import hashlib
import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np


def spec(scenario: str, planner: str, seed: int, dynamics: str = "kinematic", block: str = "comparison",
         params: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """A store spec in the contract's shape."""
    return {"scenario": scenario, "family": None, "family_params": {}, "floor_seed": None, "planner": planner,
            "seed": seed, "dynamics": dynamics, "avoidance": "yield", "coordination": "none",
            "params": dict(params or {}), "record": False, "block": block}


def decimate(traj: np.ndarray, step: float = 0.25) -> list[list[float]]:
    """Keep a point each time the arc length passes another ``step`` metres, plus the final point."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(traj, axis=0), axis=1))])
    idx = np.unique(np.searchsorted(s, np.arange(0.0, s[-1], step)))
    pts = traj[idx].tolist()
    return pts + [traj[-1].tolist()]


def run_result(scenario: str, planner: str, seed: int, dynamics: str = "kinematic", with_plan: bool = True,
               **params: Any) -> dict[str, Any]:
    """A real trial's result JSON dict (optionally with per-robot plan and trajectory)."""
    from epso.planners import plan as make_plan
    from sim.trial import run_settings, run_trial

    p = make_plan(scenario, planner, seed, **params)
    res = run_trial(scenario, planner, seed, settings=run_settings(dynamics=dynamics), plan=p)
    d = res.to_dict()
    for i, r in enumerate(d["robots"]):  # the trial's own fields when it stores them (result contract)
        if with_plan:
            r.setdefault("plan", p.robots[i].to_dict())
            if not r.get("trajectory"):
                r["trajectory"] = decimate(res.trajectory[:, i])
            r.setdefault("status", "success" if r["reached"] else "stuck")
        else:
            for k in ("plan", "trajectory", "events"):
                r.pop(k, None)
    return d


def write_store(folder: Path, rows: Iterable[tuple[Mapping[str, Any], str, Mapping[str, Any] | None]],
                meta: Mapping[str, str] | None = None) -> Path:
    """A results.sqlite in ``folder`` holding (spec, status, result) rows, written by the sweep store."""
    from sim.sweep.store import insert_trial, open_store, write_meta

    conn = open_store(folder, create=True)
    try:
        for s, status, result in rows:
            insert_trial(conn, {
                "key": hashlib.sha256(json.dumps(s, sort_keys=True).encode()).hexdigest(), "sweep": "test",
                "spec": json.dumps(s), "status": status, "result": None if result is None else json.dumps(result),
                "error": "RuntimeError: boom" if result is None else None, "started_at": 0.0, "finished_at": 1.0,
                "host": "host", "worker": "w0", "git_commit": "abc123", "version": "0.1.0"})
        write_meta(conn, meta or {"sweep": "test", "command": "epso-sim sweep test.yaml --out DIR"})
    finally:
        conn.close()
    return folder


def relabel(result: Mapping[str, Any], planner: str, scale: float = 1.0, unreach: Iterable[int] = ()) -> dict:
    """A copy of a result under another planner name, lengths/times scaled, some robots not arriving."""
    d = copy.deepcopy(dict(result))
    d["planner"] = planner
    for i, r in enumerate(d["robots"]):
        for k in ("planned_length_m", "executed_length_m", "time_to_goal_s"):
            if r.get(k) is not None:
                r[k] *= scale
        if r.get("plan"):
            r["plan"]["length_m"] *= scale
        if i in set(unreach):
            r["reached"], r["time_to_goal_s"], r["status"] = False, None, "stuck"
            if r.get("plan"):
                r["plan"]["reached_goal"] = False
    if set(unreach):
        d["status"] = "stuck"
    return d
