"""``epso-sim export mcap RESULT_DIR -o FILE``: a saved trial as MCAP, by driving its stored paths again.

result.json keeps the planned paths, the settings and the final positions but no per-tick poses
(its trajectory is decimated and has no times), so the exporter re-runs the trial from what it
stored: the same scenario, each robot's stored path (its start alone where the plan did not reach
the goal and the robot was held), the stored dynamics, avoidance, controller, time limit and step.
The trial loop is deterministic, so this is the trial again; the final positions are compared with
result.json and the difference reported (a different dependency set can move them by ulps).
Coordinated (timed) plans are not re-driven here: record them live with ``trial --mcap``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from epso.errors import InputError
from epso.scenario import load_scenario

AGREE_M = 1e-4
"""Final positions of the re-run within this of result.json's: the export says it matches (the stored paths
are rounded to 1 um, which moves the re-run by about 1e-7 m)."""


def read_result_dir(source: str | Path) -> tuple[Path, dict[str, Any]]:
    """RESULT_DIR/result.json (or the file itself) parsed; InputError naming what is missing or bad."""
    p = Path(source)
    file = p / "result.json" if p.is_dir() else p
    if not file.is_file():
        raise InputError(f"{source}: no result.json (write one with `epso-sim trial ... --out {source}`)")
    try:
        data = json.loads(file.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(f"{file}: not a result JSON ({exc})") from None
    missing = [k for k in ("scenario", "planner", "seed", "robots", "parameters") if k not in data]
    if missing:
        raise InputError(f"{file}: {missing[0]}: missing (not a trial result.json)")
    return file, data


def stored_paths(file: Path, data: dict[str, Any], scenario: Any) -> tuple[list[np.ndarray], list[dict[str, Any]]]:
    """Each robot's path to re-drive and its plan dict, from the stored plans."""
    robots = data["robots"]
    if len(robots) != len(scenario.robots):
        raise InputError(f"{file}: robots: {len(robots)} robots but scenario {scenario.name} has "
                         f"{len(scenario.robots)} (pass the trial's scenario with --scenario)")
    drive_anyway = bool(data["parameters"].get("trial", {}).get("drive_anyway", False))
    paths, plans = [], []
    for i, (r, spec) in enumerate(zip(robots, scenario.robots, strict=True)):
        plan = r.get("plan") or {}
        if plan.get("timing") is not None:
            raise InputError(f"{file}: robots[{i}].plan.timing: a coordinated (timed) plan; record it live with "
                             "`epso-sim trial ... --coordination priority --mcap FILE`")
        if "path" not in plan:
            raise InputError(f"{file}: robots[{i}].plan.path: missing (the result has no stored plan)")
        held = r.get("status") == "plan_failed" and not drive_anyway
        paths.append(np.array([spec.start], float) if held else np.asarray(plan["path"], float).reshape(-1, 2))
        plans.append(plan)
    return paths, plans


def export_trial_mcap(source: str | Path, output: str | Path, scenario: str | None = None) -> str:
    """Re-drive the trial in ``source`` with the MCAP recorder on ``output``; a one-line summary."""
    from sim.avoidance import AvoidanceParams
    from sim.control import PursuitParams
    from sim.export.mcap_recorder import McapRecorder
    from sim.trial import run_settings, run_trial

    file, data = read_result_dir(source)
    s = load_scenario(scenario or data["scenario"])
    paths, plans = stored_paths(file, data, s)
    prm = data["parameters"]
    trial = prm.get("trial", {})
    rec = McapRecorder(output, plans=plans)
    real = dict(prm.get("realism") or {})  # the resolved realism (sim.realism.runtime.parameters): again as given
    for derived in ("drawn", "actors"):  # from the seed and the scenario, not settings
        real.pop(derived, None)
    settings = run_settings(
        realism=real.pop("preset", None), localisation=real.pop("localisation", None), realism_params=real or None,
        dynamics=trial.get("dynamics", data.get("dynamics", "mujoco")), avoidance=trial.get("avoidance", "yield"),
        time_limit_s=trial.get("time_limit_s"), control_rate_hz=float(trial.get("control_rate_hz", 25.0)),
        stuck_time_s=float(trial.get("stuck_time_s", 20.0)), timestep_s=trial.get("timestep_s"),
        drive_anyway=bool(trial.get("drive_anyway", False)),
        pursuit=PursuitParams(**prm["controller"]) if "controller" in prm else None,
        avoidance_params=AvoidanceParams(**prm["avoidance"]) if "avoidance" in prm else None,
    )
    result = run_trial(s, str(data["planner"]), int(data["seed"]), settings=settings, plan=paths, observer=rec)
    stored = np.array([r["final_position"] for r in data["robots"]], float)
    diff = float(np.abs(stored - np.array([r.final_position for r in result.robots])).max())
    same = "matches" if diff <= AGREE_M and result.status == data.get("status") else "DIFFERS from"
    n = sum(rec.file.counts.values())
    return (f"wrote {rec.path}: {n} messages on {len(rec.file.counts)} channels; the re-driven trial ({result.status}, "
            f"final positions within {diff:.1e} m) {same} {file}")
