"""The trial function every executor runs: rebuild a trial from its spec, run it, never raise.

``run_group`` plans once for trials that share a plan (the same trial with kinematic, MuJoCo
and plan-only dynamics) and returns one ``WorkerResult`` per trial. A trial that raises becomes
status ``error`` with its traceback's last line; the sweep goes on. Importing this module
imports the whole trial stack, so a worker that preloads it starts each trial warm.
"""

from __future__ import annotations

import errno
import json
import os
import socket
import time
import traceback
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path
from typing import Any

import epso.planners as planners
import sim.trial as trial_module
from epso.errors import ScenarioError
from epso.files import read_text
from epso.scenario.model import Scenario, parse_scenario, resolve_scenario_path
from sim.sweep.expand import Trial
from sim.sweep.schema import PLAN_ONLY
from sim.trial.result import planned_result
from sim.trial.settings import TRIAL_KEYS, run_settings


@dataclass(frozen=True)
class WorkerResult:
    """What a worker sends back for one trial: the store row minus the driver's columns."""

    key: str
    status: str
    result: str | None
    """The result JSON text; None on error."""
    error: str | None
    started_at: float
    finished_at: float
    host: str
    worker: str
    cpu_s: float = 0.0
    """CPU seconds the worker spent on this trial (not stored; the driver sums it)."""


def run_group(trials: Sequence[Trial], record_dir: str | None = None) -> list[WorkerResult]:
    """Run trials that share a plan (see ``Trial.plan_group``); one WorkerResult each, in order."""
    started, cpu = time.time(), time.process_time()
    try:
        scenario = build_scenario(trials[0])
        plan = make_plan(scenario, trials[0].spec)
    except Exception as exc:  # noqa: BLE001 - a bad trial must not stop the sweep
        return [_error(t, exc, started) for t in trials]
    plan_cpu = time.process_time() - cpu
    outcomes = [run_one(t, scenario, plan, record_dir) for t in trials]
    first = replace(outcomes[0], started_at=started, cpu_s=outcomes[0].cpu_s + plan_cpu)
    return [first, *outcomes[1:]]  # the first trial's times include planning


def run_one(t: Trial, scenario: Scenario, plan: Any, record_dir: str | None = None) -> WorkerResult:
    """Run one trial from its plan; an exception becomes an ``error`` outcome."""
    started, cpu = time.time(), time.process_time()
    try:
        result = _drive(t, scenario, plan, record_dir)
    except OSError as exc:
        if exc.errno == errno.ENOSPC:  # not the trial's fault: the sweep stops (exit 1), no "error" row
            raise
        return _error(t, exc, started)
    except Exception as exc:  # noqa: BLE001
        return _error(t, exc, started)
    return WorkerResult(t.key, str(result["status"]), json.dumps(result), None, started, time.time(),
                   socket.gethostname(), worker_name(), time.process_time() - cpu)


def build_scenario(t: Trial) -> Scenario:
    """The trial's scenario: a built-in name, the shipped YAML of a path, or a generated floor. The
    text is parsed once per worker (``parsed_scenario``), so every group of one floor gets the same
    Scenario object and the per-scenario caches of a trial (sim.scene.cache, the optimal lengths) hit."""
    s = t.spec
    if s["family"] is not None:
        return generated_floor(s["family"], int(s["floor_seed"]), json.dumps(s["family_params"], sort_keys=True))
    if t.scenario_text is not None:
        return parsed_scenario(t.scenario_text, str(s["scenario"]))
    path = resolve_scenario_path(s["scenario"])
    return parsed_scenario(read_text(path, ScenarioError, "scenario file"), str(path))


@lru_cache(maxsize=32)
def parsed_scenario(text: str, source: str) -> Scenario:
    """``parse_scenario(text, source)``, kept per worker: keyed by the text, so an edited file parses anew."""
    return parse_scenario(text, source=source)


@lru_cache(maxsize=32)
def generated_floor(family: str, floor_seed: int, params_json: str) -> Scenario:
    """A generated floor, kept per worker: the trials of one floor (every planner, seed) reuse it."""
    from epso.generate import generate

    return generate(family, floor_seed, **json.loads(params_json))


def split_params(params: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``{"planner.K": v, "trial.K": v}`` -> (planner kwargs, trial.K values keyed as in TRIAL_KEYS)."""
    planner = {k.partition(".")[2]: v for k, v in params.items() if k.startswith("planner.")}
    trial = {k.partition(".")[2]: v for k, v in params.items() if k.startswith("trial.")}
    return planner, trial


def make_plan(scenario: Scenario, spec: Mapping[str, Any]) -> Any:
    """The trial's plan; with ``coordination: priority`` timed in space-time (epso.coordination)."""
    planner_params, _ = split_params(spec["params"])
    plan = planners.plan(scenario, spec["planner"], int(spec["seed"]), **planner_params)
    if spec["coordination"] == "priority":
        from epso.coordination.plans import coordinate_plan

        plan, _ = coordinate_plan(scenario, plan)
    return plan


def _drive(t: Trial, scenario: Scenario, plan: Any, record_dir: str | None) -> dict[str, Any]:
    """The result dict of one trial: planned only, or driven by sim.trial (recorded if asked)."""
    s = t.spec
    if s["dynamics"] == PLAN_ONLY:
        return planned_result(plan)
    _, trial_params = split_params(s["params"])
    path = Path(record_dir) / f"{t.key[:16]}.rrd" if (record_dir and t.record != "none") else None
    observer = _recorder(path) if path else None
    from sim.realism.config import realism_kwargs

    settings = run_settings(dynamics=s["dynamics"], avoidance=s["avoidance"], **realism_kwargs(s["params"]),
                            **{TRIAL_KEYS[k]: v for k, v in trial_params.items()})
    result = trial_module.run_trial(scenario, s["planner"], int(s["seed"]), settings=settings, observer=observer,
                                    plan=plan)
    if path is not None and t.record == "failures" and result.status == "success":
        path.unlink(missing_ok=True)
    return result.to_dict()


def _recorder(path: Path) -> Any:
    """A rerun recorder for one trial (every 5th step: sweeps record many trials)."""
    from sim.recording import TrialRecorder

    return TrialRecorder(path, keep_every=5)


def _error(t: Trial, exc: BaseException, started: float) -> WorkerResult:
    """An ``error`` outcome carrying the last line of the traceback."""
    last = traceback.format_exception_only(type(exc), exc)[-1].strip()
    return WorkerResult(t.key, "error", None, last, started, time.time(), socket.gethostname(), worker_name())


def worker_name() -> str:
    """This worker's name in the store: host:pid."""
    return f"{socket.gethostname()}:{os.getpid()}"
