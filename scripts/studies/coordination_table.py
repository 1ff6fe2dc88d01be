"""Compare multi-robot coordination under MuJoCo: yield / orca / thesis (reactive avoidance on
the planners' paths) against priority (planned space-time coordination, no reactive rescue),
on the crowded cases of issue 16 and the thesis maps.

    python scripts/studies/coordination_table.py [--planner epso-safe] [--seeds 0 1 2] [--workers 2]
                                         [--cases crossing-16 circle-8 ...] [--dynamics mujoco] [--out table.md]
    python scripts/studies/coordination_table.py --write            # rewrite the table in docs/coordination.md
    python scripts/studies/coordination_table.py --check [--cases thesis-env1]   # fail if the page disagrees

Prints one markdown table: per case and mode the trials that ended ``success``, robot and
shelf contact events (summed over robots and trials), the makespan (mean over successful
trials: the last robot's time to goal), the mean sum of travel times, and the smallest
centre-to-centre distance between two robots over all trials (bodies touch below 2r = 0.7 m).
``--write`` and ``--check`` work on the block between the ``coordination-table`` markers of
docs/coordination.md; with ``--cases`` or ``--modes`` only those rows are made (and checked or
replaced); the planner, dynamics and seeds line must be the page's.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from docblock import add_doc_flags, cells, has_markers, write_or_check_rows  # noqa: E402 (scripts/studies/docblock.py)

DOC = Path(__file__).resolve().parents[2] / "docs" / "coordination.md"
BEGIN, END = "<!-- coordination-table: begin -->", "<!-- coordination-table: end -->"
HEADER = ["| case | mode | success | robot contacts | shelf contacts | makespan (s) | sum of travel (s) | "
          "min separation (m) |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]

CASES = ("crossing-16", "circle-8", "corridor-bay", "corridor-deadlock", "thesis-env1", "thesis-env2", "thesis-env3")
MODES = {  # mode name -> (avoidance, coordination)
    "yield": ("yield", "none"),
    "orca": ("orca", "none"),
    "thesis": ("thesis", "none"),
    "priority": ("none", "priority"),
}


@dataclass(frozen=True)
class Run:
    """One trial's figures for the table."""

    case: str
    mode: str
    seed: int
    status: str
    robot_contacts: int
    shelf_contacts: int
    makespan_s: float | None
    sum_of_travel_s: float | None
    min_separation_m: float
    wall_s: float


def run_one(case: str, mode: str, seed: int, planner: str, dynamics: str) -> Run:
    """Plan and drive one case in one mode; figures from the TrialResult."""
    from sim.trial import run_settings, run_trial

    avoidance, coordination = MODES[mode]
    r = run_trial(case, planner, seed,
                  settings=run_settings(dynamics=dynamics, avoidance=avoidance, coordination=coordination))
    times = [x.time_to_goal_s for x in r.robots]
    done = all(t is not None for t in times)
    return Run(
        case, mode, seed, r.status,
        sum(x.robot_contacts for x in r.robots), sum(x.shelf_contacts for x in r.robots),
        max(times) if done and r.status == "success" else None,
        sum(t for t in times if t is not None) if done else None,
        min(x.min_robot_separation_m for x in r.robots), float(r.wall_time_s),
    )


def rows(runs: list[Run], cases: list[str], modes: list[str]) -> list[str]:
    """The markdown table's rows, one per case and mode."""
    lines = []
    for case in cases:
        for mode in modes:
            rs = [r for r in runs if r.case == case and r.mode == mode]
            if not rs:
                continue
            ok = [r for r in rs if r.status == "success"]
            span = [r.makespan_s for r in ok if r.makespan_s is not None]
            travel = [r.sum_of_travel_s for r in ok if r.sum_of_travel_s is not None]
            other = sorted({r.status for r in rs if r.status != "success"})
            note = f" ({', '.join(other)})" if other else ""
            lines.append(
                f"| {case} | {mode} | {len(ok)}/{len(rs)}{note} | {sum(r.robot_contacts for r in rs)} | "
                f"{sum(r.shelf_contacts for r in rs)} | {_mean(span)} | {_mean(travel)} | "
                f"{min(r.min_separation_m for r in rs):.2f} |"
            )
    return lines


def _mean(xs: list[float]) -> str:
    return f"{sum(xs) / len(xs):.1f}" if xs else "-"


def main(argv: list[str] | None = None) -> int:
    """Run every case x mode x seed (in a process pool) and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planner", default="epso-safe")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--cases", nargs="+", default=list(CASES))
    ap.add_argument("--modes", nargs="+", default=list(MODES), choices=list(MODES))
    ap.add_argument("--dynamics", default="mujoco", choices=["mujoco", "kinematic"])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", help="also write the table to this file")
    add_doc_flags(ap, "docs/coordination.md")
    a = ap.parse_args(argv)
    if (a.write or a.check) and not has_markers(DOC, BEGIN, END):
        return 2
    jobs = [(c, m, s) for c in a.cases for m in a.modes for s in a.seeds]
    runs: list[Run] = []
    from tqdm import tqdm

    with ProcessPoolExecutor(max_workers=a.workers) as pool:
        futures = [pool.submit(run_one, c, m, s, a.planner, a.dynamics) for c, m, s in jobs]
        for f in tqdm(futures, desc="trials", file=sys.stderr, disable=not sys.stderr.isatty()):
            runs.append(f.result())
    head = [f"planner {a.planner}, dynamics {a.dynamics}, seeds {' '.join(map(str, a.seeds))}", "", *HEADER]
    made = rows(runs, a.cases, a.modes)
    if a.out:
        with open(a.out, "w") as fh:
            fh.write("\n".join(head + made) + "\n")
    if a.write or a.check:
        full = set(a.cases) == set(CASES) and set(a.modes) == set(MODES)
        return write_or_check_rows(DOC, BEGIN, END, head, made, a.check, "the coordination table",
                                   key=lambda r: " | ".join(cells(r)[:2]), complete=full)
    print("\n".join(head + made))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
