"""Apply the default-reading rule of docs/planners.md: every reading of the unstated term on R1-R3.

    python scripts/studies/readings_study.py            # measure and rewrite the table in docs/planners.md
    python scripts/studies/readings_study.py --check    # measure and fail (exit 1) if the page disagrees

For each reading (epso.planners.readings.READINGS), with mpso: R1 the total fitness at the start
on thesis-env1..3 against the thesis' 291.11; R2 robot 3's mean planned length over seeds 0-4
against the thesis' mean; the share of thesis-map robots whose plan reaches the goal (seeds 0-4);
R3 the share of robots whose plan reaches the goal on warehouse and thesis-pairs floors seeds
0-19 (default family parameters, plan seed 0), and the same on the tuning floors, seeds 100-119,
on which the tuned readings' constants were chosen. About 5 minutes on one core.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from epso.generate import generate
from epso.paths import ROOT, THESIS_RESULTS
from epso.planners import map_cache, plan, resolve_params
from epso.planners.pso.fitness import Fitness, euclidean_distance
from epso.planners.readings import READINGS, TUNED_ON_FLOORS, reading_params
from epso.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from docblock import has_markers, write_or_check  # noqa: E402 (scripts/studies/docblock.py)

ENVS = ("thesis-env1", "thesis-env2", "thesis-env3")
FLOORS = ("warehouse", "thesis-pairs")
THRESHOLD = {"warehouse": 0.95, "thesis-pairs": 0.90}
TUNING_SEEDS = range(100, 120)
DOC = ROOT / "docs" / "planners.md"
BEGIN, END = "<!-- readings-study: begin -->", "<!-- readings-study: end -->"


@dataclass(frozen=True)
class ReadingRow:
    """One reading's figures on the rule's three criteria."""

    name: str
    start_totals: tuple[float, ...]
    robot3_ratio: tuple[float, ...]
    thesis_reach: float
    floor_reach: dict
    tuning_reach: dict

    @property
    def r1(self) -> bool:
        return all(abs(t / 291.11 - 1) <= 0.01 for t in self.start_totals)

    @property
    def r2(self) -> bool:
        return all(abs(r - 1) <= 0.03 for r in self.robot3_ratio)

    @property
    def r3(self) -> bool:
        return all(self.floor_reach[f] >= THRESHOLD[f] for f in FLOORS)

    @property
    def tuning_mean(self) -> float:
        return float(np.mean([self.tuning_reach[f] for f in FLOORS]))


def start_total(env: str, params: dict) -> float:
    """Total fitness (eq. 3.6 + the reading's term) of the three robots at their starts."""
    s = load_scenario(env)
    cfg = resolve_params(s, "mpso", params).swarm
    grid = map_cache(s, cfg.resolution_m).grid
    starts = np.array([r.start for r in s.robots], dtype=float)
    goals = np.array([r.goal for r in s.robots], dtype=float)
    return float(Fitness(grid, euclidean_distance(goals), starts, s.robot.radius, cfg).at_waypoints(starts).sum())


def measure(name: str, seeds: int, floors: int) -> ReadingRow:
    """The rule's figures for reading ``name``."""
    params = reading_params(name)
    ref = yaml.safe_load(THESIS_RESULTS.read_text())["comparison"]
    totals, ratios, reach = [], [], []
    for env in ENVS:
        totals.append(start_total(env, params))
        plans = [plan(env, "mpso", seed, **params) for seed in range(seeds)]
        thesis_r3 = ref[env.removeprefix("thesis-")]["mean"]["mpso"]["length"][2]
        ratios.append(float(np.mean([p.robots[2].length_m for p in plans])) / thesis_r3)
        reach += [r.reached_goal for p in plans for r in p.robots]
    floor_reach = {f: floor_share(f, range(floors), params) for f in FLOORS}
    tuning_reach = {f: floor_share(f, TUNING_SEEDS, params) for f in FLOORS}
    return ReadingRow(name, tuple(totals), tuple(ratios), float(np.mean(reach)), floor_reach, tuning_reach)


def floor_share(family: str, seeds: range, params: dict) -> float:
    """Share of robots whose mpso plan (seed 0) reaches the goal on the family's floors ``seeds``."""
    plans = [plan(generate(family, s), "mpso", 0, **params) for s in seeds]
    return float(np.mean([r.reached_goal for p in plans for r in p.robots]))


def choose(rows: list[ReadingRow]) -> tuple[str, str]:
    """The rule of docs/planners.md with its amendments: the reading it picks and by which step."""
    for need, label in ((("r1", "r2", "r3"), "R1-R3"), (("r2", "r3"), "R2-R3 (R1 dropped)"), (("r3",), "R3 only")):
        ok = [r for r in rows if all(getattr(r, c) for c in need)]
        if ok:
            best = max(ok, key=lambda r: (r.thesis_reach, -len(READINGS.get(r.name))))
            return best.name, label
    ok = [r for r in rows if r.tuning_reach["warehouse"] >= THRESHOLD["warehouse"]]
    if not ok:
        return "", "none meets R3 or the fallback"
    best = max(ok, key=lambda r: (r.tuning_mean, r.name not in TUNED_ON_FLOORS))
    return best.name, "no reading meets R3; second amendment: best mean reach on the tuning floors"


def table(rows: list[ReadingRow], seeds: int, floors: int) -> list[str]:
    """The page's table and the rule's outcome."""
    out = [
        f"| reading | R1 start totals (thesis 291.11) | R2 robot 3 / thesis, seeds 0-{seeds - 1} | "
        f"thesis-map robots reaching | R3 warehouse 0-{floors - 1} | R3 thesis-pairs 0-{floors - 1} | "
        "tuning warehouse 100-119 | tuning thesis-pairs 100-119 | qualifies |",
        "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | --- |",
    ]
    mark = lambda ok: "" if ok else " ✗"  # noqa: E731
    for r in rows:
        tuned = " (tuned on 100-119)" if r.name in TUNED_ON_FLOORS else ""
        out.append(
            f"| `{r.name}`{tuned} | {' / '.join(f'{t:.1f}' for t in r.start_totals)}{mark(r.r1)} | "
            f"{' / '.join(f'{x:.3f}' for x in r.robot3_ratio)}{mark(r.r2)} | {100 * r.thesis_reach:.0f} % | "
            + " | ".join(f"{100 * r.floor_reach[f]:.0f} %{mark(r.floor_reach[f] >= THRESHOLD[f])}" for f in FLOORS)
            + " | " + " | ".join(f"{100 * r.tuning_reach[f]:.0f} %" for f in FLOORS)
            + f" | {'yes' if r.r1 and r.r2 and r.r3 else 'no'} |"
        )
    name, label = choose(rows)
    out += ["", f"Rule outcome: **`{name}`** ({label})." if name else f"Rule outcome: {label}."]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--floors", type=int, default=20)
    ap.add_argument("--check", action="store_true", help="fail if docs/planners.md's table differs")
    a = ap.parse_args(argv)
    if not has_markers(DOC, BEGIN, END):  # before five minutes of measuring
        return 2
    rows = [measure(n, a.seeds, a.floors) for n in READINGS.names()]
    return write_or_check(DOC, BEGIN, END, table(rows, a.seeds, a.floors), a.check, "the readings table")


if __name__ == "__main__":
    sys.exit(main())
