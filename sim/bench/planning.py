"""Planning figures: the vectorised swarm against a per-particle loop, plan() time per planner."""

from __future__ import annotations

import time

import numpy as np

from epso.planners import map_cache, plan, resolve_params
from epso.planners.pso.config import SwarmParams
from epso.planners.pso.fitness import Fitness, euclidean_distance
from epso.planners.pso.reference import RecordingRng, reference_swarm
from epso.planners.pso.swarm import swarm_search
from epso.scenario.model import load_scenario
from sim.bench.common import PSO_PLANNERS, SCENARIO, Tick, tick_once


def bench_plans(repeats: int, scenario: str = SCENARIO, tick: Tick | None = None) -> dict[str, dict[str, float]]:
    """Seconds per plan() for each planner (map cache warm), over seeds 0..repeats-1."""
    s = load_scenario(scenario)
    t0 = time.perf_counter()
    map_cache(s, SwarmParams().resolution_m)
    cold = time.perf_counter() - t0
    out: dict[str, dict[str, float]] = {"_grid_build": {"seconds": cold}}
    for name in PSO_PLANNERS:
        plan(s, name, 0)  # warm geodesic fields too
        times, evals = [], []
        for seed in range(repeats):
            t = time.perf_counter()
            p = plan(s, name, seed)
            times.append(time.perf_counter() - t)
            evals.append(p.evaluations)
            tick_once(tick)
        out[name] = {
            "mean_s": float(np.mean(times)),
            "min_s": float(np.min(times)),
            "evaluations": float(np.mean(evals)),
            "evals_per_s": float(np.sum(evals) / np.sum(times)),
        }
    return out


def bench_swarm(
    repeats: int, scenario: str = SCENARIO, loop_repeats: int = 1, tick: Tick | None = None
) -> dict[str, float]:
    """Fitness evaluations per second: vectorised swarm_search vs the per-particle loop (medians)."""
    s = load_scenario(scenario)
    params = resolve_params(s, "mpso-tuned").swarm  # 10 updates per search: the work a per-particle loop repeats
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
    tick_once(tick)
    rec = RecordingRng(np.random.default_rng(0))
    vec = swarm_search(rec, centers, fit, params, bounds)  # type: ignore[arg-type]
    loop_times = []
    for _ in range(max(1, loop_repeats)):
        t = time.perf_counter()
        loop_pos, loop_fit = reference_swarm(rec.draws, centers, fit, params, bounds)
        loop_times.append(time.perf_counter() - t)
        tick_once(tick)
    vec_time, loop_time = float(np.median(vec_times)), float(np.median(loop_times))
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

