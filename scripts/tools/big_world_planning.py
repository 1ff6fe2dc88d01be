"""Planning time and memory on the largest world that validates: one dense field against tiles.

    python scripts/tools/big_world_planning.py dense|tiled PLANNER [--seed 0]

Plans the 500 x 500 m, 3-robot world of tests/data/big500.yaml (also the CLI tests') in this process and
prints ``plan()``'s CPU and wall seconds and the process's peak RSS (VmHWM). ``dense`` raises
epso.maps.tiled.DENSE_MAX_CELLS so the whole 0.1 m field is one raster (the old behaviour);
run each mode in its own process, as peak RSS is per process.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import epso.maps.tiled as tiled_grid
from epso.planners import plan
from epso.scenario import load_scenario

BIG = Path(__file__).resolve().parents[2] / "tests" / "data" / "big500.yaml"
"""The world, shared with the CLI tests."""


def main() -> None:
    """Plan once and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=("dense", "tiled"))
    parser.add_argument("planner")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if args.mode == "dense":
        tiled_grid.DENSE_MAX_CELLS = 10**12
    scenario = load_scenario(BIG)
    cpu, wall = time.process_time(), time.perf_counter()
    result = plan(scenario, args.planner, args.seed)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    hwm = next(line for line in open("/proc/self/status") if line.startswith("VmHWM:")).split()[1]
    reached = sum(r.reached_goal for r in result.robots)
    print(f"{args.mode} {args.planner}: plan cpu {cpu:.2f} s, wall {wall:.2f} s, peak RSS {int(hwm) / 1024:.0f} MB, "
          f"{reached}/{len(result.robots)} robots reach their goal")


if __name__ == "__main__":
    main()
