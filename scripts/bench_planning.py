"""Planning speed on this machine: plan() per planner on thesis-env1 (3 robots), and the
vectorised swarm against a straightforward per-particle Python loop of the same update.

Both swarms run in this process on the same problem with the same random numbers, so the
ratio is meaningful on a busy machine and the loop checks that the vectorised update is
the same update (identical best waypoints). The measuring lives in sim.bench (also run by
``epso-sim bench``); this prints it. Run:

    python scripts/bench_planning.py [--repeats 5] [--json]
"""

from __future__ import annotations

import argparse
import json

from sim.bench import PSO_PLANNERS, SCENARIO, bench_plans, bench_swarm


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    plans = bench_plans(args.repeats)
    swarm = bench_swarm(args.repeats)
    if args.json:
        print(json.dumps({"plans": plans, "swarm": swarm}, indent=2))
        return
    print(f"{SCENARIO}, 3 robots; occupancy grid build (once per process): {plans['_grid_build']['seconds']:.2f} s")
    print(f"{'planner':<10} {'mean s':>8} {'min s':>8} {'evals':>8} {'evals/s':>10}")
    for name in PSO_PLANNERS:
        r = plans[name]
        print(f"{name:<10} {r['mean_s']:>8.3f} {r['min_s']:>8.3f} {r['evaluations']:>8.0f} {r['evals_per_s']:>10.0f}")
    print(
        f"one waypoint search ({swarm['evaluations_per_search']} evaluations): vectorised "
        f"{swarm['vectorised_s'] * 1e3:.1f} ms ({swarm['vectorised_evals_per_s']:.0f} evals/s), per-particle loop "
        f"{swarm['loop_s'] * 1e3:.0f} ms ({swarm['loop_evals_per_s']:.0f} evals/s): {swarm['speedup']:.0f}x faster; "
        f"same best waypoints (max diff {swarm['same_result_max_diff_m']:.1e} m)"
    )


if __name__ == "__main__":
    main()
