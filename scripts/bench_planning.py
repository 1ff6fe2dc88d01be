"""Planning speed on this machine: plan() per planner on thesis-env1 (3 robots), and the
vectorised swarm against a straightforward per-particle Python loop of the same update.

Both swarms run in this process on the same problem with the same random numbers, so the
ratio is meaningful on a busy machine and the loop checks that the vectorised update is
the same update (identical best waypoints). Run:

    python scripts/bench_planning.py [--repeats 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from epso.planners import PLANNERS, map_cache, plan, resolve_params
from epso.pso import Fitness, PsoParams, _project, coefficient_schedule, euclidean_distance, swarm_search
from epso.scenario import load_scenario

SCENARIO = "thesis-env1"


def bench_plans(repeats: int) -> dict[str, dict[str, float]]:
    """Seconds per plan() for each planner (map cache warm), over seeds 0..repeats-1."""
    s = load_scenario(SCENARIO)
    t0 = time.perf_counter()
    map_cache(s, PsoParams().resolution_m)
    cold = time.perf_counter() - t0
    out: dict[str, dict[str, float]] = {"_grid_build": {"seconds": cold}}
    for name in PLANNERS:
        plan(s, name, 0)  # warm geodesic fields too
        times, evals = [], []
        for seed in range(repeats):
            t = time.perf_counter()
            p = plan(s, name, seed)
            times.append(time.perf_counter() - t)
            evals.append(p.evaluations)
        out[name] = {
            "mean_s": float(np.mean(times)),
            "min_s": float(np.min(times)),
            "evaluations": float(np.mean(evals)),
            "evals_per_s": float(np.sum(evals) / np.sum(times)),
        }
    return out


class _RecordingRng:
    """Wraps a Generator and keeps every array it hands out, so the loop can replay them."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.draws: list[np.ndarray] = []

    def uniform(self, *args, **kwargs):
        a = self.rng.uniform(*args, **kwargs)
        self.draws.append(a)
        return a

    def random(self, *args, **kwargs):
        a = self.rng.random(*args, **kwargs)
        self.draws.append(a)
        return a


def loop_swarm(draws: list[np.ndarray], centers: np.ndarray, fitness: Fitness, params: PsoParams, bounds):
    """The same PSO update written particle by particle (the naive implementation), replaying ``draws``."""
    n_r, n_p, radius = len(centers), params.swarm_size, params.search_radius_m
    ang, rad = draws[0], radius * np.sqrt(draws[1])
    vmax = params.velocity_limit * radius
    best_pos, best_fit = [], []
    for r in range(n_r):
        sub = Fitness(fitness.grid, _row(fitness.distance, r, n_r), centers[r : r + 1], fitness.radius, params)
        x = [None] * n_p
        v = [np.zeros(2) for _ in range(n_p)]
        pb, pbf = [None] * n_p, [0.0] * n_p
        for i in range(n_p):
            p = centers[r] + rad[r, i] * np.array([np.cos(ang[r, i]), np.sin(ang[r, i])])
            x[i] = _project(p[None, None], centers[r : r + 1], radius, bounds)[0, 0]
            pb[i], pbf[i] = x[i].copy(), float(sub(x[i][None, None])[0, 0])
        g = int(np.argmin(pbf))
        for k, (w, c1, c2) in enumerate(coefficient_schedule(params)):
            r1, r2 = draws[2 + 2 * k][r], draws[3 + 2 * k][r]
            gbest = pb[g].copy()
            for i in range(n_p):
                v[i] = w * v[i] + c1 * r1[i] * (pb[i] - x[i]) + c2 * r2[i] * (gbest - x[i])
                speed = np.linalg.norm(v[i])
                if speed > vmax:
                    v[i] = v[i] * (vmax / speed)
                x[i] = _project((x[i] + v[i])[None, None], centers[r : r + 1], radius, bounds)[0, 0]
                f = float(sub(x[i][None, None])[0, 0])
                if f < pbf[i]:
                    pb[i], pbf[i] = x[i].copy(), f
            g = int(np.argmin(pbf))
        best_pos.append(pb[g])
        best_fit.append(pbf[g])
    return np.array(best_pos), np.array(best_fit)


def _row(distance, r: int, n_r: int):
    """Distance function of robot r alone, from the all-robot one."""

    def one(points: np.ndarray) -> np.ndarray:
        full = np.zeros((n_r, *points.shape[1:]))
        full[r] = points[0]
        return distance(full)[r : r + 1]

    return one


def bench_swarm(repeats: int) -> dict[str, float]:
    """Fitness evaluations per second: vectorised swarm_search vs the per-particle loop."""
    s = load_scenario(SCENARIO)
    params = resolve_params(s, "mpso")
    grid = map_cache(s, params.resolution_m).grid
    centers = np.array([r.start for r in s.robots], dtype=float)
    goals = np.array([r.goal for r in s.robots], dtype=float)
    radius = s.robot.radius + 0.5 * params.resolution_m
    fit = Fitness(grid, euclidean_distance(goals), centers, radius, params)
    bounds = (grid.width, grid.height)
    evals = len(centers) * params.swarm_size * (params.inner_iterations + 1)

    vec_times = []
    for seed in range(repeats):
        t = time.perf_counter()
        swarm_search(np.random.default_rng(seed), centers, fit, params, bounds)
        vec_times.append(time.perf_counter() - t)
    rec = _RecordingRng(np.random.default_rng(0))
    vec = swarm_search(rec, centers, fit, params, bounds)  # type: ignore[arg-type]
    t = time.perf_counter()
    loop_pos, loop_fit = loop_swarm(rec.draws, centers, fit, params, bounds)
    loop_time = time.perf_counter() - t
    vec_time = float(np.median(vec_times))
    return {
        "evaluations_per_search": evals,
        "vectorised_s": vec_time,
        "loop_s": loop_time,
        "vectorised_evals_per_s": evals / vec_time,
        "loop_evals_per_s": evals / loop_time,
        "speedup": loop_time / vec_time,
        "same_result_max_diff_m": float(np.abs(loop_pos - vec.best).max()),
        "same_fitness_max_diff": float(np.abs(loop_fit - vec.best_fitness).max()),
    }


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
    for name in PLANNERS:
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
