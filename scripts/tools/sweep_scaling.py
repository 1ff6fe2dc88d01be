"""Sweep throughput per worker count, measured in one process on the same trials.

Runs the chosen trials of a sweep file through the real driver (local executor, a fresh
SQLite store each time) with each worker count and prints wall time, trials per second and
the speedup over the first count (sim.bench.scaling, which ``epso-sim bench`` can call). Run:

    python scripts/tools/sweep_scaling.py models/sweeps/thesis.yaml --runs 1 --block comparison --workers 1,2
"""

from __future__ import annotations

import argparse
import json

from sim.bench.scaling import worker_scaling
from sim.sweep.expand import expand
from sim.sweep.schema import load_sweep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", help="sweep file")
    ap.add_argument("--runs", type=int, default=None, help="seeds per setting (as reproduce --runs)")
    ap.add_argument("--block", action="append", default=[], help="only these blocks (repeatable)")
    ap.add_argument("--dynamics", action="append", default=[], help="only these dynamics (repeatable)")
    ap.add_argument("--workers", default="1,2", help="comma list of worker counts (default 1,2)")
    ap.add_argument("--executor", default="local")
    ap.add_argument("--repeats", type=int, default=1, help="interleave the counts this many times, report medians")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    sweep = load_sweep(args.file)
    if args.runs:
        sweep = sweep.with_runs(args.runs)
    trials = [t for t in expand(sweep) if (not args.block or t.spec["block"] in args.block)
              and (not args.dynamics or t.spec["dynamics"] in args.dynamics)]
    rows = worker_scaling(trials, [int(n) for n in args.workers.split(",")], args.executor, args.repeats)
    if args.json:
        print(json.dumps([r.__dict__ for r in rows], indent=2))
        return
    print(f"{len(trials)} trials of {args.file}")
    print(f"{'workers':>7} {'wall_s':>8} {'trials/s':>9} {'speedup':>8} {'cpu_s':>8} {'core share':>10}")
    for r in rows:
        share = r.cpu_s / (r.wall_s * r.workers) if r.wall_s else 0.0  # 1.0: each worker had a core to itself
        print(f"{r.workers:>7} {r.wall_s:>8.2f} {r.trials_per_s:>9.3f} {r.speedup:>8.2f} {r.cpu_s:>8.1f} "
              f"{share:>10.2f}")


if __name__ == "__main__":
    main()
