"""Every thesis map x seed x planner, under MuJoCo and on the kinematic twin: the closing-note table.

    python scripts/studies/thesis_trials.py [--envs thesis-env1,thesis-env2,thesis-env3] [--seeds 0,1,2]
        [--planners mpso,epso,epso-safe] [--avoidance yield] [--json out.json] [--check rows.json]

Prints one line per trial (status, contacts, wall time, twin-vs-physics gap) and a summary:
status counts per planner, shelf contacts, mean wall time per trial and sim-s per wall-s,
and per map the mean relative gap between twin and physics in executed length and time to
goal (robots that reached their goal in both).

Its table feeds a closing note, not a docs page, so ``--check ROWS.json`` holds a run against the
rows an earlier run saved with ``--json``: exit 1 when a trial of both differs in a figure that
is not a time (statuses, contacts, arrivals, twin gaps to 1e-4), 2 when the file is unreadable.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

from epso.planners import plan as make_plan
from epso.scenario import load_scenario
from sim.trial import run_settings, run_trial

COMPARED = ("status", "twin_status", "shelf_contacts", "robot_contacts", "reached")
"""Row fields ``--check`` demands equal; the gaps are compared to ``GAP_TOLERANCE``, times never."""
GAPS = ("gap_length", "gap_time", "mean_gap_length", "mean_gap_time")
GAP_TOLERANCE = 1e-4


def _differences(old: dict, new: dict) -> list[str]:
    """The compared fields in which two rows of one trial differ."""
    out = [f"{k} {old.get(k)!r} -> {new[k]!r}" for k in COMPARED if old.get(k) != new[k]]
    for k in GAPS:
        a, b = old.get(k), new[k]
        if (a is None) != (b is None) or (a is not None and abs(a - b) > GAP_TOLERANCE):
            out.append(f"{k} {a!r} -> {b!r}")
    return out


def saved_rows(saved: Path) -> dict[tuple, dict] | None:
    """The rows of a ``--json`` file by (env, planner, seed); None (one ``error:`` line) when unreadable."""
    try:
        return {(r["env"], r["planner"], r["seed"]): r for r in json.loads(saved.read_text(encoding="utf-8"))}
    except (OSError, ValueError, KeyError, TypeError) as e:
        print(f"error: {saved}: not a --json file of this script ({e})", file=sys.stderr)
        return None


def check(saved: Path, old: dict[tuple, dict], rows: list[dict]) -> int:
    """Exit code of ``--check``: 0 when every trial run matches its saved row, 1 listing the differences."""
    bad = []
    for r in rows:
        k = (r["env"], r["planner"], r["seed"])
        diff = ["not in the file"] if k not in old else _differences(old[k], r)
        if diff:
            bad.append(f"{' '.join(map(str, k))}: {'; '.join(diff)}")
    print(f"{saved}: {len(rows) - len(bad)} of {len(rows)} trials agree" + "".join(f"\n  {b}" for b in bad))
    return 1 if bad else 0


def trial_row(s: Any, env: str, planner: str, seed: int, avoidance: str) -> dict:
    """One trial under MuJoCo and on the twin from one plan, as a row (its line printed)."""
    p = make_plan(s, planner, seed)
    phys = run_trial(s, planner, seed, settings=run_settings(avoidance=avoidance), plan=p)
    twin = run_trial(s, planner, seed, settings=run_settings(avoidance=avoidance, dynamics="kinematic"), plan=p)
    gaps_l, gaps_t = [], []
    for a, b in zip(phys.robots, twin.robots, strict=True):
        if a.reached and b.reached:
            gaps_l.append(abs(b.executed_length_m - a.executed_length_m) / a.executed_length_m)
            gaps_t.append(abs(b.time_to_goal_s - a.time_to_goal_s) / a.time_to_goal_s)
    row = {
        "env": env, "planner": planner, "seed": seed, "status": phys.status, "message": phys.message,
        "twin_status": twin.status,
        "shelf_contacts": sum(r.shelf_contacts for r in phys.robots),
        "robot_contacts": sum(r.robot_contacts for r in phys.robots),
        "reached": sum(r.reached for r in phys.robots),
        "wall_s": phys.wall_time_s, "sim_s": phys.sim_time_s, "loop_s": phys.loop_wall_s,
        "plan_s": phys.planning_time_s,
        "gap_length": max(gaps_l) if gaps_l else None, "gap_time": max(gaps_t) if gaps_t else None,
        "mean_gap_length": statistics.mean(gaps_l) if gaps_l else None,
        "mean_gap_time": statistics.mean(gaps_t) if gaps_t else None,
    }
    gl = "-" if row["gap_length"] is None else f"{100 * row['gap_length']:.1f}%"
    gt = "-" if row["gap_time"] is None else f"{100 * row['gap_time']:.1f}%"
    print(f"{env} {planner:<9} seed {seed}: {phys.status:<9} twin {twin.status:<9} reached "
          f"{row['reached']}/{len(phys.robots)} shelf {row['shelf_contacts']} robot "
          f"{row['robot_contacts']} wall {phys.wall_time_s:5.2f} s (plan {phys.planning_time_s:.2f}) "
          f"sim {phys.sim_time_s:6.1f} s; twin gap max length {gl} time {gt}  {phys.message}",
          flush=True)
    return row


def print_summary(rows: list[dict], envs: list[str]) -> None:
    """Status counts, contacts and speed per planner; twin-vs-physics gaps per map."""
    print("\nsummary")
    by_planner = defaultdict(list)
    for r in rows:
        by_planner[r["planner"]].append(r)
    for planner, rs in by_planner.items():
        counts = Counter(r["status"] for r in rs)
        twin_counts = Counter(r["twin_status"] for r in rs)
        print(f"  {planner:<9} physics {dict(counts)}; twin {dict(twin_counts)}; shelf contacts "
              f"{sum(r['shelf_contacts'] for r in rs)}; mean wall {statistics.mean(r['wall_s'] for r in rs):.2f} s "
              f"per trial, {sum(r['sim_s'] for r in rs) / sum(r['wall_s'] for r in rs):.1f} sim-s/wall-s "
              f"({sum(r['sim_s'] for r in rs) / sum(r['loop_s'] for r in rs):.1f} in the loop)")
    for env in envs:
        rs = [r for r in rows if r["env"] == env and r["mean_gap_length"] is not None]
        if rs:
            print(f"  {env}: twin vs physics, mean over reached robots: length "
                  f"{100 * statistics.mean(r['mean_gap_length'] for r in rs):.2f}% (max "
                  f"{100 * max(r['gap_length'] for r in rs):.2f}%), time "
                  f"{100 * statistics.mean(r['mean_gap_time'] for r in rs):.2f}% (max "
                  f"{100 * max(r['gap_time'] for r in rs):.2f}%)")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", default="thesis-env1,thesis-env2,thesis-env3")
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--planners", default="mpso,epso,epso-safe")
    ap.add_argument("--avoidance", default="yield")
    ap.add_argument("--json", help="also write all rows to this file")
    ap.add_argument("--check", type=Path, metavar="ROWS.json", help="fail if a trial differs from this --json file")
    args = ap.parse_args(argv)
    old = saved_rows(args.check) if args.check else None
    if args.check and old is None:
        return 2
    envs = args.envs.split(",")
    rows = []
    for env in envs:
        s = load_scenario(env)
        rows += [trial_row(s, env, planner, int(seed), args.avoidance)
                 for planner in args.planners.split(",") for seed in args.seeds.split(",")]
    print_summary(rows, envs)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=2)
    return check(args.check, old, rows) if old is not None else 0


if __name__ == "__main__":
    sys.exit(main())
