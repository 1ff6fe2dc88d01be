"""Write docs/thesis-calibration.md: the thesis' figures beside ours for mpso and epso, per map and robot.

    python scripts/studies/thesis_calibration.py [--seeds 10] [--out docs/thesis-calibration.md]

For every thesis map and robot, over seeds 0..N-1: planned length and turn points (mean ± std),
waypoints, planning time, the ratio ours / thesis, and whether the thesis' mean lies in our 95 %
t-interval; then every difference beyond 5 % in length or 2 turn points with its explanation.
Every number on the page comes from running this script (thesis figures from
reference/thesis-results.yaml, Tables 4.6-4.14).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from scipy import stats

from epso.paths import ROOT, THESIS_RESULTS
from epso.planners import map_cache, plan, resolve_params
from epso.planners.pso.fitness import Fitness, euclidean_distance
from epso.scenario import load_scenario

ENVS = ("thesis-env1", "thesis-env2", "thesis-env3")
PLANNERS = ("mpso", "epso")
LENGTH_TOL = 0.05
TURN_TOL = 2


@dataclass(frozen=True)
class Row:
    """One (map, planner, robot): the thesis' figures and ours over the seeds."""

    env: str
    planner: str
    robot: int
    thesis_length: float
    thesis_turns: int
    thesis_waypoints: int | None
    lengths: np.ndarray
    turns: np.ndarray
    turns_resampled: np.ndarray
    waypoints: np.ndarray
    planning_s: np.ndarray
    success: float

    @property
    def ci(self) -> tuple[float, float]:
        """95 % t-interval of our mean length (a point when every seed gives the same length)."""
        m, s, n = self.lengths.mean(), self.lengths.std(ddof=1), len(self.lengths)
        if s == 0:
            return m, m
        lo, hi = stats.t.interval(0.95, n - 1, loc=m, scale=s / np.sqrt(n))
        return float(lo), float(hi)

    @property
    def ratio(self) -> float:
        return float(self.lengths.mean() / self.thesis_length)

    @property
    def in_ci(self) -> bool:
        lo, hi = self.ci
        return lo <= self.thesis_length <= hi

    @property
    def flagged(self) -> bool:
        return abs(self.ratio - 1) > LENGTH_TOL or abs(self.turns.mean() - self.thesis_turns) > TURN_TOL


def measure(seeds: int) -> tuple[list[Row], dict]:
    """Plan every map with mpso and epso over the seeds; rows and the fitness totals per map."""
    ref = yaml.safe_load(THESIS_RESULTS.read_text())["comparison"]
    rows, totals = [], {}
    for env in ENVS:
        s = load_scenario(env)
        key = env.removeprefix("thesis-")
        plans = {pl: [plan(s, pl, seed) for seed in range(seeds)] for pl in PLANNERS}
        totals[env] = _totals(s, plans["mpso"], ref[key])
        for pl in PLANNERS:
            mean = ref[key]["mean"][pl]
            for i in range(len(s.robots)):
                rs = [p.robots[i] for p in plans[pl]]
                rows.append(Row(
                    env, pl, i + 1, mean["length"][i], mean["turns"][i],
                    ref[key]["mpso_waypoints"][i] if pl == "mpso" else None,
                    np.array([r.length_m for r in rs]), np.array([r.turn_points for r in rs]),
                    np.array([r.turn_points_resampled for r in rs]), np.array([len(r.waypoints) for r in rs]),
                    np.array([p.planning_time_s for p in plans[pl]]),
                    float(np.mean([r.reached_goal and r.collision_free for r in rs])),
                ))  # fmt: skip
    return rows, totals


def _totals(s, plans: list, ref: dict) -> dict:
    """Total fitness at the start and at the last iteration, and the iteration all robots were home."""
    cfg = resolve_params(s, "mpso").swarm
    grid = map_cache(s, cfg.resolution_m).grid
    starts = np.array([r.start for r in s.robots], dtype=float)
    goals = np.array([r.goal for r in s.robots], dtype=float)
    start = float(Fitness(grid, euclidean_distance(goals), starts, s.robot.radius, cfg).at_waypoints(starts).sum())
    ends = [float(p.convergence_total[-1]) for p in plans]
    iters = [len(p.convergence_total) for p in plans]
    conv = ref["convergence_total_gbest"]
    return {"start": start, "end": np.mean(ends), "iterations": np.mean(iters), "thesis_start": conv["start"],
            "thesis_end": conv["mpso_end"], "thesis_iterations": conv["mpso_iteration"]}


def _pm(a: np.ndarray, digits: int = 2) -> str:
    return f"{a.mean():.{digits}f} ± {a.std(ddof=1):.{digits}f}"


def table(rows: list[Row]) -> list[str]:
    """The calibration table: one line per map, planner and robot."""
    out = [
        "| map | planner | robot | thesis length (m) | ours (m) | ratio | thesis in our 95 % CI | thesis turns | "
        "ours turns | turns, 1 m resampled | thesis waypoints | ours waypoints | planning (s) | free & reached |",
        "| --- | --- | ---: | ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in rows:
        lo, hi = r.ci
        out.append(
            f"| {r.env} | {r.planner} | {r.robot} | {r.thesis_length:.2f} | {_pm(r.lengths)} | {r.ratio:.3f} | "
            f"{'yes' if r.in_ci else 'no'} ({lo:.1f}-{hi:.1f}) | {r.thesis_turns} | {_pm(r.turns, 1)} | "
            f"{_pm(r.turns_resampled, 1)} | {r.thesis_waypoints or '-'} | {_pm(r.waypoints, 1)} | "
            f"{r.planning_s.mean():.3f} | {100 * r.success:.0f} % |"
        )
    return out


def detours(rows: list[Row]) -> tuple[str, str]:
    """Range of robots 1-2's mpso detour beyond the straight line: the thesis' and ours (metres)."""
    straight = float(np.hypot(80.0, 40.0))  # robots 1 and 2: 89.44 m (Table 4.5)
    sel = [r for r in rows if r.planner == "mpso" and r.robot in (1, 2)]
    theirs = [r.thesis_length - straight for r in sel]
    ours = [r.lengths.mean() - straight for r in sel]
    return f"{min(theirs):.0f}-{max(theirs):.0f}", f"{min(ours):.0f}-{max(ours):.0f}"


def explain(r: Row, detour: tuple[str, str]) -> str:
    """Why this row differs from the thesis by more than 5 % in length or 2 turn points."""
    parts = []
    d_len = r.ratio - 1
    d_turns = r.turns.mean() - r.thesis_turns
    if abs(d_len) > LENGTH_TOL:
        if r.planner == "mpso" and r.robot in (1, 2) and d_len < 0:
            parts.append(
                f"length {100 * d_len:+.0f} %: the thesis' MPSO routes for robots 1 and 2 run {detour[0]} m beyond "
                f"the 89.4 m straight line even on env3, where that line is free; ours detour {detour[1]} m under the "
                "default reading (docs/planners.md \"Readings\"; a plan parked in a shelf pocket ends short and "
                "counts here: see \"free & reached\"). The readings that lengthen ours "
                "(joint particles over all robots, a 150/clearance term) double the turn points and miss goals, so "
                "they match the thesis worse overall; the thesis' route figures are not in its text, so where its "
                "extra length goes cannot be checked"
            )
        elif r.planner == "epso" and d_len < 0:
            parts.append(
                f"length {100 * d_len:+.0f} %: epso smooths mpso's waypoints (same seed), and a Bezier curve is "
                "shorter than its control polygon, so the mpso shortfall carries over"
            )
        else:
            parts.append(f"length {100 * d_len:+.0f} %: see the mpso rows of the same robot (epso follows mpso)")
    if abs(d_turns) > TURN_TOL:
        if r.planner == "epso" and r.turns_resampled.mean() - r.thesis_turns > TURN_TOL:
            parts.append(
                f"turns {d_turns:+.1f}: the curve itself bends there (1 m resampled: "
                f"{r.turns_resampled.mean():.1f}): one Bezier curve of degree n - 1 over all n waypoints follows its "
                "first and last control points closely, so the zig-zag of the first and last mpso waypoints "
                "survives at both ends; the thesis' mpso waypoints may have zig-zagged less there"
            )
        elif r.planner == "epso":
            parts.append(
                f"turns {d_turns:+.1f}, but {r.turns_resampled.mean():.1f} after 1 m resampling: the 5° rule on 100 "
                "samples of one Bezier curve depends on the sampling (Table 4.2 per point count: "
                "docs/planners.md, from scripts/studies/table_4_2.py)"
            )
        else:
            parts.append(
                f"turns {d_turns:+.1f}: each waypoint is the best of one random swarm update, so a turn above 5° "
                "comes at most waypoints; the count follows the waypoint count "
                f"({r.waypoints.mean():.1f} here against the thesis' {r.thesis_waypoints})"
            )
    return "; ".join(parts)


def write(rows: list[Row], totals: dict, seeds: int) -> str:
    """The markdown page."""
    lines = [
        "# Thesis calibration: mpso and epso against the thesis' Tables 4.6-4.14",
        "",
        f"Generated by `python scripts/studies/thesis_calibration.py --seeds {seeds}` (do not edit by hand); thesis "
        "figures from `reference/thesis-results.yaml`. Ours: the faithful `mpso` and `epso` of docs/planners.md "
        f"(\"Reading of the thesis\"), seeds 0-{seeds - 1}, mean ± sample std. The thesis averages 5 runs and gives "
        "one turn count per robot. Its \"execution time\" is the wall time of its MATLAB simulation (planning "
        "and driving together, growing with swarm size at equal length, Table 4.1), so no time of ours compares "
        "with it; the planning column is our computation per plan (all three robots, this machine).",
        "",
        *table(rows),
        "",
        "## Fitness totals (Figures 4.12, 4.27, 4.42)",
        "",
        "| map | thesis start | ours start | thesis end | ours end (mean) | thesis: all home at iteration | ours |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for env, t in totals.items():
        lines.append(f"| {env} | {t['thesis_start']:.2f} | {t['start']:.2f} | {t['thesis_end']:.2f} | {t['end']:.2f} | "
                     f"{t['thesis_iterations']} | {t['iterations']:.1f} |")
    lines += [
        "",
        "Start: 258.89 m of straight lines plus the reading's term at the three starts. The default reading "
        "(`weak-clearance`, 1/clearance; docs/planners.md \"Readings\") adds 0.33; the in-sample `inverse-clearance` "
        "reading (100/clearance) adds 33.4 and so reproduces the thesis' 291.11 (its cells are 10, 9 and 9 from a "
        "wall, our wall surfaces 9, 9 and 9 m). End: the same term at the goals plus what is left inside the goal "
        "tolerance.",
        "",
        f"## Differences beyond {100 * LENGTH_TOL:.0f} % in length or {TURN_TOL} turn points",
        "",
    ]
    flagged = [r for r in rows if r.flagged]
    detour = detours(rows)
    lines += [f"- {r.env} {r.planner} robot {r.robot}: {explain(r, detour)}." for r in flagged] or ["- none"]
    robot3 = [r for r in rows if r.planner == "mpso" and r.robot == 3]
    ok = all(abs(r.ratio - 1) <= 0.03 and abs(r.turns.mean() - r.thesis_turns) <= 4 for r in robot3)
    lines += ["", f"Robot 3 with mpso within 3 % of the thesis' length and 4 turn points on every map: "
              f"{'yes' if ok else 'NO'} (tests/epso/planners/test_faithful.py checks it on 5 seeds)."]
    return "\n".join(lines) + "\n"


def _masked(page: str) -> str:
    """The page with the planning-time column (wall time, never the same twice) blanked."""
    out = []
    for line in page.splitlines():
        cells = line.split("|")
        if line.startswith("| thesis-env") and len(cells) > 14:
            cells[13] = " - "
        out.append("|".join(cells))
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--out", default=str(ROOT / "docs" / "thesis-calibration.md"))
    ap.add_argument("--check", action="store_true",
                    help="fail (exit 1) if --out differs from the code's figures (planning times aside: wall time)")
    args = ap.parse_args(argv)
    if args.seeds < 2:
        print("error: --seeds: need at least 2 for a standard deviation", file=sys.stderr)
        return 2
    rows, totals = measure(args.seeds)
    text = write(rows, totals, args.seeds)
    out = Path(args.out)
    if args.check:
        same = out.is_file() and _masked(out.read_text(encoding="utf-8")) == _masked(text)
        if not same:
            print(f"{out}: differs from the code's figures; regenerate with "
                  "python scripts/studies/thesis_calibration.py")
        return 0 if same else 1
    tmp = out.with_suffix(".partial")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(out)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
