"""The timestep study of issue 12: which MuJoCo step keeps the trial results of a 0.5 ms reference.

    python scripts/studies/timestep_study.py [--steps 0.5,1,2,3,4,5] [--workers 2] [--only SUBSTRING]
    python scripts/studies/timestep_study.py --write                 # rewrite the table in docs/trials.md
    python scripts/studies/timestep_study.py --check --only wall     # fail if the page's rows disagree

Cases: the three thesis maps with the three swarm planners (seed 0, default avoidance), and
the contact-heavy cases: a wall drive and a head-on swap without avoidance (the golden
setups of tests/helpers/golden_results.py), the corridor-bay swap, and 16 robots crossing the
centre of crossing-16 on straight paths. Each case is planned once and driven at every step.
Per step and case it reports the statuses, contact counts (shelf + robot), and against 0.5 ms
the largest relative change of time to goal and executed length, the tracking RMS change and
the energy change; a step passes when every case keeps the statuses and contact counts and
time and length stay within 1 %. Prints a markdown table (docs/trials.md "Timestep").
``--write`` and ``--check`` work on the block between the ``timestep-table`` markers of
docs/trials.md, rows matched by case and step; ``--check`` skips the loop speed-up cell (a time,
measured under whatever load); with ``--only`` only those cases' rows are made.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "helpers"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from docblock import add_doc_flags, cells, has_markers, same_but, write_or_check_rows  # noqa: E402 (scripts/studies/docblock.py)

DOC = Path(__file__).resolve().parents[2] / "docs" / "trials.md"
BEGIN, END = "<!-- timestep-table: begin -->", "<!-- timestep-table: end -->"
HEADER = ["| case | step | status | contacts | Δ time to goal | Δ length | Δ tracking RMS | Δ energy "
          "| loop speed-up | ok |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
DEFAULT_STEPS = "0.5,1,2,3,4,5"
SPEED_UP = 8
"""The loop speed-up cell: a measured time, not compared by ``--check``."""

TOLERANCE = 0.01
"""Largest relative change of time to goal and executed length against the reference."""
THESIS = [(m, p) for m in ("thesis-env1", "thesis-env2", "thesis-env3") for p in ("mpso", "epso", "epso-safe")]
CONTACT_CASES = ("wall-drive-none", "head-on-none", "corridor-bay", "crossing-16")


def case_names() -> list[str]:
    """Every case of the study, thesis maps first."""
    return [f"{m}/{p}" for m, p in THESIS] + list(CONTACT_CASES)


def _case_call(name: str) -> tuple[Any, str, dict[str, Any]]:
    """(scenario, planner label, run_settings keys plus explicit ``plan`` paths) of a case."""
    from golden_results import SWAP, SWAP_PATHS, WALL, WALL_PATHS

    from epso.scenario import load_scenario

    if "/" in name:
        m, p = name.split("/")
        return m, p, {}
    if name == "wall-drive-none":
        return WALL, "into-wall", {"plan": [np.array(p, float) for p in WALL_PATHS], "avoidance": "none",
                                   "stuck_time_s": 3}
    if name == "head-on-none":
        return SWAP, "straight", {"plan": [np.array(p, float) for p in SWAP_PATHS], "avoidance": "none",
                                  "stuck_time_s": 3}
    if name == "corridor-bay":
        return "corridor-bay", "epso-safe", {}
    s = load_scenario("crossing-16")
    return s, "straight", {"plan": [np.array([r.start, r.goal], float) for r in s.robots], "time_limit_s": 90.0}


def run_case(name: str, steps: tuple[float, ...]) -> dict[str, Any]:
    """Plan ``name`` once and drive it at every step; the per-step summaries."""
    from epso.planners import plan as make_plan
    from epso.scenario import load_scenario, scenario_from_dict
    from sim.trial import run_settings, run_trial

    scenario, planner, kwargs = _case_call(name)
    scenario = scenario_from_dict(scenario) if isinstance(scenario, dict) else load_scenario(scenario)
    given = kwargs.pop("plan", None)
    plan = make_plan(scenario, planner, 0) if given is None else given
    out = {}
    for h in steps:
        r = run_trial(scenario, planner, 0, settings=run_settings(timestep_s=h / 1000.0, **kwargs), plan=plan)
        out[h] = {
            "status": r.status,
            "robot_status": [x.status for x in r.robots],
            "contacts": sum(x.shelf_contacts + x.robot_contacts for x in r.robots),
            "ttg": [x.time_to_goal_s for x in r.robots],
            "length": [x.executed_length_m for x in r.robots],
            "rms": [x.tracking_error_rms_m for x in r.robots],
            "energy": sum(x.energy_j for x in r.robots),
            "loop_cpu_s": r.loop_cpu_s,
            "sim_s": r.sim_time_s,
        }
    return out


def _rel(a: list, b: list) -> float:
    """Largest |a - b| / b over robots where both exist (inf if only one is None)."""
    worst = 0.0
    for x, y in zip(a, b, strict=True):
        if x is None or y is None:
            if (x is None) != (y is None):
                return math.inf
            continue
        worst = max(worst, abs(x - y) / max(abs(y), 1e-9))
    return worst


def compare(runs: dict[float, dict], ref: float) -> dict[float, dict[str, Any]]:
    """Each step's figures against the reference step."""
    base = runs[ref]
    out = {}
    for h, r in runs.items():
        same_status = r["robot_status"] == base["robot_status"] and r["status"] == base["status"]
        dt, dl = _rel(r["ttg"], base["ttg"]), _rel(r["length"], base["length"])
        out[h] = {
            "status": r["status"], "same_status": same_status, "contacts": r["contacts"],
            "same_contacts": r["contacts"] == base["contacts"], "d_time": dt, "d_length": dl,
            "d_rms_mm": 1000 * max(abs(x - y) for x, y in zip(r["rms"], base["rms"], strict=True)),
            "d_energy": (r["energy"] - base["energy"]) / max(base["energy"], 1e-9),
            "speed": base["loop_cpu_s"] / max(r["loop_cpu_s"], 1e-9),
            "ok": same_status and r["contacts"] == base["contacts"] and dt <= TOLERANCE and dl <= TOLERANCE,
        }
    return out


def rows(results: dict[str, dict[float, dict]]) -> list[str]:
    """The markdown table's rows: one per case and step."""
    rows = []
    for name, cmp in results.items():
        for h, c in cmp.items():
            rows.append(
                f"| {name} | {h:g} ms | {c['status']}{'' if c['same_status'] else ' (≠)'} | {c['contacts']}"
                f"{'' if c['same_contacts'] else ' (≠)'} | {100 * c['d_time']:.2f} % | {100 * c['d_length']:.2f} % | "
                f"{c['d_rms_mm']:.1f} mm | {100 * c['d_energy']:+.1f} % | {c['speed']:.2f}× | "
                f"{'yes' if c['ok'] else 'no'} |")
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", default=DEFAULT_STEPS, help="steps in ms; the first is the reference")
    ap.add_argument("--workers", type=int, default=2, help="processes (the machine is shared: at most 2)")
    ap.add_argument("--only", default="", help="only cases whose name contains this")
    add_doc_flags(ap, "docs/trials.md", " (speed-up aside)")
    args = ap.parse_args(argv)
    if (args.write or args.check) and not has_markers(DOC, BEGIN, END):
        return 2
    steps = tuple(float(x) for x in args.steps.split(","))
    names = [n for n in case_names() if args.only in n]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=min(2, args.workers)) as pool:
        futures = {n: pool.submit(run_case, n, steps) for n in names}
        results = {}
        for n, f in futures.items():
            results[n] = compare(f.result(), steps[0])
            print(f"done {n} ({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)
    made = rows(results)
    code = 0
    if args.write or args.check:
        code = write_or_check_rows(DOC, BEGIN, END, HEADER, made, args.check, "the timestep table",
                                   key=lambda r: " | ".join(cells(r)[:2]), same=same_but((SPEED_UP,)),
                                   complete=len(names) == len(case_names()) and args.steps == DEFAULT_STEPS)
    else:
        print("\n".join(HEADER + made))
    print()
    for h in steps[1:]:
        bad = [n for n, c in results.items() if not c[h]["ok"]]
        print(f"{h:g} ms: {'passes every case' if not bad else 'fails ' + ', '.join(bad)}")
    passing = [h for h in steps[1:] if all(c[h]["ok"] for c in results.values())]
    print(f"largest passing step: {max(passing):g} ms" if passing else "no step passes")
    return code


if __name__ == "__main__":
    raise SystemExit(main())
