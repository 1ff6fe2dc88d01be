"""Readings of the thesis' MPSO swarm itself (not its unstated term) against issue 22's two unmet Done-when lines.

    python scripts/studies/swarm_readings.py            # measure and rewrite the table in docs/planners.md
    python scripts/studies/swarm_readings.py --check    # measure and fail (exit 1) if the page disagrees

Each variant changes one place where the swarm's reading could depart from chapter 3 / §4.3
(updates per waypoint, the search region's bounds and shape, the end of the path), all under
the default unstated term. For each, with mpso: the route shape on the thesis maps (mean
waypoints per robot and robot 3's turn points, seeds 0-4, against the thesis' Figures 4.7-4.39),
robot 3's mean planned length over seeds 0-4 against the thesis' mean (Done-when: within 3 % on
every map), the share of thesis-map robots reaching the goal, the share reaching on warehouse
and thesis-pairs floors 0-19 at plan seed 0 (Done-when: >= 95 % and >= 90 %), the tuning floors
100-119, and thesis-pairs 0-19 over plan seeds 0-4 (how much of a pass is the seed). The
``bounded-box`` variant (particles drawn in, and clamped to, a square around the waypoint: the
lb/ub bounds of a MATLAB PSO) and ``monotone best`` (a waypoint only where it beats the robot's
current fitness) are not planner parameters: this study swaps the swarm module's functions for
their rows only. About 6 minutes of CPU (15 of wall on the shared machine).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

import epso.planners.pso.swarm as swarm_module
from epso.generate import generate
from epso.paths import ROOT, THESIS_RESULTS
from epso.planners import plan

sys.path.insert(0, str(Path(__file__).resolve().parent))
from docblock import write_or_check  # noqa: E402 (scripts/studies/docblock.py)

ENVS = ("thesis-env1", "thesis-env2", "thesis-env3")
DOC = ROOT / "docs" / "planners.md"
BEGIN, END = "<!-- swarm-readings: begin -->", "<!-- swarm-readings: end -->"
SEEDS = range(5)
FLOORS = range(20)
TUNING = range(100, 120)


@dataclass(frozen=True)
class Variant:
    """One reading of the swarm: its planner parameters, the passage it rests on, and its swap of swarm code."""

    name: str
    params: dict
    rests_on: str
    patch: str = ""
    """``box`` (box_region) or ``monotone`` (monotone_best); empty: the planner as it is."""


VARIANTS = (
    Variant("default (today)", {}, "1 update per waypoint over the outer K = 30 (docs/planners.md)"),
    Variant("no goal append", {"snap_goal": False}, "robot 3 lengths below the 80 m line (Tables 4.7-4.13)"),
    Variant("bounded-disc", {"confine_to_disc": True}, "§4.3 'Within this search region, all particles ... search'"),
    Variant("bounded-box", {"confine_to_disc": True}, "§3.3.2 'a predefined search space' as MATLAB lb/ub",
            patch="box"),
    Variant("monotone best", {}, "§3.2 a new best only 'if it has a better fitness value'", patch="monotone"),
    Variant("few updates", {"inner_iterations": 5, "schedule": "inner"}, "§3.3.2 'each time with a few iterations'"),
    Variant("few updates, outer schedule", {"inner_iterations": 5}, "the same, eq. 3.3-3.5 over the waypoints"),
    Variant("few updates, bounded", {"inner_iterations": 5, "schedule": "inner", "confine_to_disc": True},
            "§3.3.2 and §4.3 together"),
    Variant("30 updates per waypoint", {"inner_iterations": 30, "schedule": "inner"},
            "Table 4.4's 30 iterations as each waypoint's run (§3.4.3 'a single run')"),
    Variant("30 updates, outer schedule", {"inner_iterations": 30}, "the same, eq. 3.3-3.5 over the waypoints"),
)


@contextlib.contextmanager
def swapped(patch: str) -> Iterator[None]:
    """The swarm module with ``patch``'s functions in place for the block (nothing for an empty patch)."""
    saved = swarm_module.initial_swarm, swarm_module.keep_in, swarm_module.swarm_search
    if patch == "box":
        swarm_module.initial_swarm, swarm_module.keep_in = box_region()
    elif patch == "monotone":
        swarm_module.swarm_search = monotone_best(saved[2])
    try:
        yield
    finally:
        swarm_module.initial_swarm, swarm_module.keep_in, swarm_module.swarm_search = saved


def monotone_best(search: Callable) -> Callable:
    """``search`` whose best is refused (the robot stays put, no waypoint added) unless it beats the fitness at
    the robot's current waypoint: the global best only ever improves."""

    def run(rng: np.random.Generator, centers: np.ndarray, fitness: Callable, *args: object) -> object:
        res = search(rng, centers, fitness, *args)
        here = fitness(np.asarray(centers, dtype=float)[:, None, :])[:, 0]
        refused = np.where(res.best_fitness >= here, swarm_module.PENALTY_COLLISION, res.best_fitness)
        return swarm_module.SwarmResult(res.best, refused, res.evaluations)

    return run


def box_region() -> tuple[Callable, Callable]:
    """``initial_swarm`` and ``keep_in`` for particles drawn uniformly in, and clamped to, the square of half
    side search_radius_m around the waypoint."""

    def initial(rng: np.random.Generator, centers: np.ndarray, p: object) -> tuple[np.ndarray, np.ndarray]:
        r = p.search_radius_m
        x = centers[:, None, :] + r * rng.uniform(-1.0, 1.0, (len(centers), p.swarm_size, 2))
        return x, p.initial_speed * r * rng.uniform(-1.0, 1.0, x.shape)

    def keep(x: np.ndarray, centers: np.ndarray, p: object, bounds: tuple[float, float]) -> np.ndarray:
        r = p.search_radius_m
        x = np.clip(x, centers[:, None, :] - r, centers[:, None, :] + r)
        return np.clip(x, 0.0, np.asarray(bounds))

    return initial, keep


@dataclass(frozen=True)
class Row:
    """One variant's figures."""

    variant: Variant
    waypoints: tuple[float, float, float]
    turns3: float
    robot3_ratio: tuple[float, ...]
    thesis_reach: float
    warehouse: float
    pairs: float
    tuning: tuple[float, float]
    pairs_seeds: tuple[float, ...]

    @property
    def robot3_met(self) -> bool:
        return all(abs(r - 1) <= 0.03 for r in self.robot3_ratio)

    @property
    def reach_met(self) -> bool:
        return self.warehouse >= 0.95 and self.pairs >= 0.90


def share(family: str, seeds: range, params: dict, plan_seed: int = 0) -> float:
    """Share of robots whose mpso plan reaches the goal on the family's floors ``seeds``."""
    plans = [plan(generate(family, s), "mpso", plan_seed, **params) for s in seeds]
    return float(np.mean([r.reached_goal for p in plans for r in p.robots]))


def measure(v: Variant) -> Row:
    """Every figure of the table for variant ``v``."""
    ref = yaml.safe_load(THESIS_RESULTS.read_text())["comparison"]
    with swapped(v.patch):
        ratios, reach, wps, turns = [], [], [], []
        for env in ENVS:
            plans = [plan(env, "mpso", s, **v.params) for s in SEEDS]
            thesis_r3 = ref[env.removeprefix("thesis-")]["mean"]["mpso"]["length"][2]
            ratios.append(float(np.mean([p.robots[2].length_m for p in plans])) / thesis_r3)
            reach += [r.reached_goal for p in plans for r in p.robots]
            wps.append([np.mean([len(p.robots[i].waypoints) for p in plans]) for i in range(3)])
            turns.append(np.mean([p.robots[2].turn_points for p in plans]))
        pairs_seeds = tuple(share("thesis-pairs", FLOORS, v.params, s) for s in SEEDS)
        return Row(v, tuple(float(x) for x in np.mean(wps, axis=0)), float(np.mean(turns)), tuple(ratios),
                   float(np.mean(reach)), share("warehouse", FLOORS, v.params), pairs_seeds[0],
                   (share("warehouse", TUNING, v.params), share("thesis-pairs", TUNING, v.params)), pairs_seeds)


def thesis_shape() -> str:
    """The thesis' mean waypoints per robot and robot 3's mean turn points over its three maps."""
    ref = yaml.safe_load(THESIS_RESULTS.read_text())["comparison"]
    maps = [ref[e.removeprefix("thesis-")] for e in ENVS]
    wps = np.mean([m["mpso_waypoints"] for m in maps], axis=0)
    turns = np.mean([m["mean"]["mpso"]["turns"][2] for m in maps])
    return f"{' / '.join(f'{w:.1f}' for w in wps)}; {turns:.1f}"


def table(rows: list[Row]) -> list[str]:
    """The page's table."""
    pct = lambda x: f"{100 * x:.1f} %"  # noqa: E731
    mark = lambda ok: "" if ok else " ✗"  # noqa: E731
    out = [
        "| variant | rests on | waypoints r1 / r2 / r3; robot 3 turns (thesis " + thesis_shape() + ") | "
        "robot 3 / thesis env1 / env2 / env3 | thesis-map robots reaching | warehouse 0-19 | thesis-pairs 0-19 | "
        "tuning warehouse / thesis-pairs 100-119 | thesis-pairs 0-19, plan seeds 0-4 (mean; range) | both lines |",
        "| --- | --- | --- | --- | ---: | ---: | ---: | --- | --- | --- |",
    ]
    for r in rows:
        ps = r.pairs_seeds
        out.append(
            f"| {r.variant.name} | {r.variant.rests_on} | {' / '.join(f'{w:.1f}' for w in r.waypoints)}; "
            f"{r.turns3:.1f} | {' / '.join(f'{x:.3f}' for x in r.robot3_ratio)}{mark(r.robot3_met)} | "
            f"{pct(r.thesis_reach)} | {pct(r.warehouse)}{mark(r.warehouse >= 0.95)} | "
            f"{pct(r.pairs)}{mark(r.pairs >= 0.90)} | {pct(r.tuning[0])} / {pct(r.tuning[1])} | "
            f"{pct(float(np.mean(ps)))}; {pct(min(ps))}-{pct(max(ps))} | "
            f"{'yes' if r.robot3_met and r.reach_met else 'no'} |"
        )
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="fail if docs/planners.md's table differs")
    a = ap.parse_args(argv)
    rows = []
    for v in VARIANTS:
        rows.append(measure(v))
        print(table(rows)[-1], file=sys.stderr, flush=True)
    return write_or_check(DOC, BEGIN, END, table(rows), a.check, "the swarm-readings table")


if __name__ == "__main__":
    sys.exit(main())
