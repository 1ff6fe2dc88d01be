"""The result-JSON golden cases shared by tests/contracts/test_result_goldens.py and
scripts/fixtures/make_result_goldens.py.

Every thesis map x planner x seed 0-2 x dynamics x avoidance mode, plus the hidden-style
cases of tests/sim/trial/test_trial.py (head-on swap, x-crossing, wall drive, injected NaN, timeout).
A case's golden is its result JSON with ``wall_time_s``, ``planning_time_s``, ``setup_time_s`` and the
``versions`` block removed, written compactly (no spaces) in the result's own key order.

``compare`` is how a golden is judged (docs/design.md "Goldens"): strings, booleans, integers
(statuses, reasons, event kinds, contact and turn counts) and the JSON's shape exactly; floats
within what the physics allows across dependency versions (relative ``KINEMATIC_RTOL`` for the
twin, ``MUJOCO_RTOL`` under MuJoCo, never looser than that absolute below 1; integrated jerk within
``JERK_RTOL``, a third difference that magnifies ulps); the chaotic cases
(``is_chaotic``: MuJoCo cases where two robots touched and push each other, where an ulp grows into
seconds) compare only the statuses and each robot's first contact (time and place). ``exact=True`` is byte identity, for
refactors that promise it (``pytest --exact-goldens`` or ``EPSO_EXACT_GOLDENS=1``).
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

GOLDEN_DIR = Path(__file__).resolve().parents[1] / "golden" / "results"
MAPS = ("thesis-env1", "thesis-env2", "thesis-env3")
PLANNERS = ("mpso", "epso", "epso-safe")
SEEDS = (0, 1, 2)
DYNAMICS = ("mujoco", "kinematic")
AVOIDANCE = ("yield", "thesis", "none")
TIMINGS = ("wall_time_s", "planning_time_s", "setup_time_s")
UNSTABLE = (*TIMINGS, "versions")
"""Keys dropped from a golden: timings, and the dependency versions (they name the machine's set)."""
KINEMATIC_RTOL = 1e-8
"""The twin's numbers moved by up to 3.6e-9 relative from numpy 2.x to 2.4.6 (min_clearance_m of
thesis-env2 epso-safe: a sum over thousands of ticks of sin/cos that SVML rounds differently)."""
MUJOCO_RTOL = 1e-6
"""Non-chaotic MuJoCo cases moved by up to 6.8e-7 relative (mujoco 4.2.0 against the previous set)."""
JERK_RTOL = 1e-3
"""Integrated jerk (``jerk_linear``, ``jerk_angular``) is a third difference of the trajectory over
dt³: it magnifies the ulps the other numbers move by. Measured between two machines of the same
kind with the same locked versions (AVX2 against AVX-512 Xeons), over every non-chaotic golden: up to
7.3e-5 relative under MuJoCo (thesis-env1 epso s1, robot2) and 6.1e-7 on the twin (thesis-env2
epso-safe s1), while every other number stayed inside its rtol."""
JERK_KEYS = ("jerk_linear", "jerk_angular")
ROUNDED_QUANTUM = 1e-4
"""Trajectory points and event places are rounded to 4 decimals: a tiny move can flip the last digit."""
def is_chaotic(golden: dict) -> bool:
    """A MuJoCo golden in which two robots touched: after a robot-robot contact the robots push each
    other (no avoidance, or the thesis' reactive mode) and ulps grow chaotically, so such a case
    compares only statuses and each robot's first contact. Measured when the goldens were regenerated
    for mujoco 4.2.0: the 9 cases that moved beyond MUJOCO_RTOL (3.9e-4 to 2e-2 relative, or later
    events changed) are all such cases; the 6 other such cases moved less that time. A regression
    that adds a contact still fails (the golden has none), and one that removes it changes a status."""
    return golden.get("dynamics") == "mujoco" and any(r.get("robot_contacts", 0) > 0 for r in golden["robots"])

EASY = {
    "name": "easy",
    "world": {"width": 20, "height": 20},
    "obstacles": [{"kind": "box", "name": "shelf", "min": [8, 7], "max": [12, 13]}],
    "robots": [{"name": "r1", "start": [3, 10], "goal": [17, 10]}, {"name": "r2", "start": [3, 3], "goal": [17, 3]}],
}
SWAP = {
    "name": "swap",
    "world": {"width": 20, "height": 10},
    "robots": [{"name": "a", "start": [3, 5], "goal": [17, 5]}, {"name": "b", "start": [17, 5], "goal": [3, 5]}],
}
CROSS = {
    "name": "cross",
    "world": {"width": 30, "height": 18},
    "robots": [{"name": "a", "start": [27, 14], "goal": [3, 4]}, {"name": "b", "start": [3, 14], "goal": [27, 4]}],
}
WALL = {
    "name": "wall",
    "world": {"width": 10, "height": 10},
    "robots": [{"name": "r1", "start": [5, 5], "goal": [8, 5], "heading_deg": 0}],
}
CORRIDOR = {  # 1.2 m wide, 12 m long, open bays at both ends (the passing places)
    "name": "corridor-narrow",
    "world": {"width": 24, "height": 7},
    "obstacles": [{"kind": "box", "name": "south", "min": [6, 1], "max": [18, 2.9]},
                  {"kind": "box", "name": "north", "min": [6, 4.1], "max": [18, 6]}],
    "robots": [{"name": "a", "start": [2, 3.5], "goal": [22, 3.5]},
               {"name": "b", "start": [22, 3.5], "goal": [2, 3.5]}],
}
SWAP_PATHS = ([[3, 5], [17, 5]], [[17, 5], [3, 5]])
CROSS_PATHS = ([[27, 14], [3, 4]], [[3, 14], [27, 4]])
WALL_PATHS = ([[5, 5], [9.8, 5]],)


@dataclass(frozen=True)
class Case:
    """One golden: a file name and the run_trial call that produces it (``kwargs``: run_settings
    keys, and ``paths``: explicit paths given as the plan)."""

    name: str
    scenario: Any
    planner: str
    seed: int
    kwargs: tuple[tuple[str, Any], ...] = ()
    hook: str | None = None
    """Name of a control hook in HOOKS (NaN injection), or None."""

    @property
    def path(self) -> Path:
        return GOLDEN_DIR / f"{self.name}.json"

    @property
    def slow(self) -> bool:
        """Outside the default run: seeds 1-2, and at seed 0 all but one avoidance mode per
        (map, planner, dynamics), chosen as a Latin square (every map and every planner meets
        every mode in both dynamics; the twin's square is shifted by one, so each (map, planner)
        is driven in two modes)."""
        if not isinstance(self.scenario, str):
            return False
        d = dict(self.kwargs)
        if self.seed != 0:
            return True
        shift = DYNAMICS.index(d["dynamics"])
        k = (MAPS.index(self.scenario) + PLANNERS.index(self.planner) + shift) % len(AVOIDANCE)
        return d["avoidance"] != AVOIDANCE[k]


def _nan_after_1s_first_wheel(t: float, wheels: np.ndarray) -> None:
    if t > 1.0:
        wheels[0, 0] = np.nan


def _nan_after_1s_all(t: float, wheels: np.ndarray) -> None:
    if t > 1.0:
        wheels[:] = np.nan


HOOKS: dict[str, Callable[[float, np.ndarray], None]] = {
    "nan-first-wheel": _nan_after_1s_first_wheel,
    "nan-all": _nan_after_1s_all,
}


def _hidden_cases() -> list[Case]:
    def paths(ps: tuple) -> tuple:
        return ("paths", tuple(tuple(map(tuple, p)) for p in ps))

    cases = [
        Case("case-easy-epso-safe", EASY, "epso-safe", 0),
        Case("case-easy-mpso-s3", EASY, "mpso", 3),
        Case("case-easy-timeout", EASY, "epso-safe", 0, (("time_limit_s", 3.0),)),
        Case("case-head-on-swap-yield", SWAP, "straight", 0, (paths(SWAP_PATHS), ("avoidance", "yield"))),
        Case("case-head-on-swap-none", SWAP, "straight", 0,
             (paths(SWAP_PATHS), ("avoidance", "none"), ("stuck_time_s", 3))),
        Case("case-wall-drive-none", WALL, "into-wall", 0,
             (paths(WALL_PATHS), ("avoidance", "none"), ("stuck_time_s", 3))),
        Case("case-wall-drive-yield", WALL, "into-wall", 0, (paths(WALL_PATHS), ("stuck_time_s", 3))),
        Case("case-nan-mujoco", EASY, "epso-safe", 0, (), "nan-first-wheel"),
        Case("case-nan-kinematic", EASY, "epso-safe", 0, (("dynamics", "kinematic"),), "nan-all"),
    ]
    for dyn in DYNAMICS:
        cases.append(Case(f"case-x-crossing-{dyn}", CROSS, "straight", 0, (paths(CROSS_PATHS), ("dynamics", dyn))))
    return cases


def all_cases() -> list[Case]:
    """Every golden case, thesis maps first."""
    cases = [
        Case(f"{m}-{p}-s{s}-{dyn}-{av}", m, p, s, (("dynamics", dyn), ("avoidance", av)))
        for m in MAPS for p in PLANNERS for s in SEEDS for dyn in DYNAMICS for av in AVOIDANCE
    ]
    return cases + _hidden_cases()


@lru_cache(maxsize=32)
def _plan(scenario: str, planner: str, seed: int) -> Any:
    """Plan once per (map, planner, seed): the six trials on it share the plan (same result JSON)."""
    from epso.planners import plan
    from epso.scenario import load_scenario

    return plan(load_scenario(scenario), planner, seed)


def run_case(case: Case) -> str:
    """The case's golden text: compact result JSON without the timings, with a trailing newline."""
    from epso.scenario import load_scenario, scenario_from_dict
    from sim.trial import run_settings, run_trial

    kwargs = dict(case.kwargs)
    paths = kwargs.pop("paths", None)
    plan = None if paths is None else [np.asarray(p, dtype=float) for p in paths]
    if isinstance(case.scenario, str):
        scenario = load_scenario(case.scenario)
        plan = _plan(case.scenario, case.planner, case.seed)
    else:
        scenario = scenario_from_dict(case.scenario)
    hook = None if case.hook is None else HOOKS[case.hook]
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)  # MuJoCo writes MUJOCO_LOG.TXT into the working directory on a warning
        try:
            result = run_trial(scenario, case.planner, case.seed, settings=run_settings(**kwargs), plan=plan,
                               control_hook=hook)
        finally:
            os.chdir(cwd)
    d = result.to_dict()
    for key in UNSTABLE:
        d.pop(key, None)
    return json.dumps(d, separators=(",", ":")) + "\n"


def compare(case: Case, expected: str, got: str, *, exact: bool = False) -> list[str]:
    """Why ``got`` does not match the golden text ``expected`` (empty: it matches); see the module doc."""
    if got == expected:
        return []
    if exact:
        return ["not byte-identical (exact mode)"]
    old, new = json.loads(expected), json.loads(got)
    if is_chaotic(old):
        return _compare_chaotic(_outline(old), _outline(new))
    rtol = KINEMATIC_RTOL if dict(case.kwargs).get("dynamics") == "kinematic" else MUJOCO_RTOL
    return _compare_values(old, new, rtol, "")


def _compare_values(a: Any, b: Any, rtol: float, key: str) -> list[str]:
    """Recursive comparison: shape and non-floats exactly, floats within ``rtol`` (absolute below 1)."""
    if isinstance(a, dict) and isinstance(b, dict):
        if list(a) != list(b):
            return [f"{key or '.'}: keys differ ({sorted(set(a) ^ set(b))})"]
        return [p for k in a for p in _compare_values(a[k], b[k], rtol, f"{key}.{k}" if key else k)]
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{key}: length {len(a)} -> {len(b)}"]
        pairs = enumerate(zip(a, b, strict=True))
        return [p for i, (x, y) in pairs for p in _compare_values(x, y, rtol, f"{key}[{i}]")]
    if isinstance(a, float) and isinstance(b, float):
        quantum = ROUNDED_QUANTUM if ("trajectory" in key or ".xy[" in key) else 0.0
        tol = max(rtol, JERK_RTOL) if key.endswith(JERK_KEYS) else rtol
        if abs(a - b) <= tol * max(abs(a), abs(b), 1.0) + quantum * (1 + 1e-9):
            return []
        return [f"{key}: {a!r} -> {b!r} (beyond {tol:g})"]
    if type(a) is not type(b) or a != b:
        return [f"{key}: {a!r} -> {b!r}"]
    return []


def _outline(d: dict) -> dict:
    """What a chaotic case keeps: statuses and each robot's first contact (time, place, with)."""
    def first_contact(r: dict) -> Any:
        return next(({k: e.get(k) for k in ("t", "xy", "with")} for e in r["events"] if e["kind"] == "contact"), None)

    robots = [{"name": r["name"], "status": r["status"], "first_contact": first_contact(r)} for r in d["robots"]]
    return {"status": d["status"], "robots": robots}


def _compare_chaotic(a: dict, b: dict) -> list[str]:
    return _compare_values(a, b, MUJOCO_RTOL, "")
