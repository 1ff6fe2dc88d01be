"""Summarise the unseen-floor benchmark (models/sweeps/generalisation.yaml) from its results store.

Prints, per block and planner: trials, success rate with a 95 % Wilson interval, and the
spread of planned length across floors against across planner seeds (the issue's test that
generated floors are real replicates). Planned length per trial is the mean over its robots.

    python scripts/studies/generalisation_summary.py runs/generalisation
"""

from __future__ import annotations

import argparse
import statistics
from collections import defaultdict

from scipy.stats import binomtest

from sim.sweep.store import read_trials


def trial_length(result: dict) -> float | None:
    """Mean planned length over the trial's robots (None without a result)."""
    robots = (result or {}).get("robots") or []
    # the path each robot tracks: epso's smoothed curve where there is one, not mpso's shared polyline
    lengths = [r["smoothed_length_m"] if r.get("smoothed_length_m") is not None else r["planned_length_m"]
               for r in robots if r.get("planned_length_m") is not None]
    return statistics.fmean(lengths) if lengths else None


def main() -> None:
    """Read the store and print one line per block and planner."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", help="sweep output directory (DIR/results.sqlite)")
    args = parser.parse_args()
    trials = read_trials(args.dir)
    cells: dict[tuple[str, str], list] = defaultdict(list)
    for t in trials:
        cells[(t.spec["block"], t.spec["planner"])].append(t)
    wall = max(t.finished_at for t in trials) - min(t.started_at for t in trials)
    print(f"{len(trials)} trials, first start to last finish {wall / 60:.1f} min")
    print(f"{'block':<22} {'planner':<10} {'n':>4} {'success':>8} {'95% CI':>15}  "
          f"{'sd across floors':>16} {'sd across seeds':>15}  statuses")
    for (block, planner), ts in sorted(cells.items()):
        ok = sum(t.status == "success" for t in ts)
        ci = binomtest(ok, len(ts)).proportion_ci(method="wilson")
        by_floor: dict[int, dict[int, float]] = defaultdict(dict)
        for t in ts:
            length = trial_length(t.result)
            if length is not None:
                by_floor[t.spec["floor_seed"]][t.spec["seed"]] = length
        seed0 = [v[0] for v in by_floor.values() if 0 in v]
        across_floors = statistics.stdev(seed0) if len(seed0) > 1 else float("nan")
        pairs = [statistics.stdev(v.values()) for v in by_floor.values() if len(v) > 1]
        across_seeds = statistics.fmean(pairs) if pairs else float("nan")
        counts = defaultdict(int)
        for t in ts:
            counts[t.status] += 1
        status_text = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        print(f"{block:<22} {planner:<10} {len(ts):>4} {ok / len(ts):>8.2f} "
              f"[{ci.low:.2f}, {ci.high:.2f}]  {across_floors:>14.2f} m {across_seeds:>13.2f} m  {status_text}")


if __name__ == "__main__":
    main()
