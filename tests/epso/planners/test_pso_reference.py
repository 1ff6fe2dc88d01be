"""The vectorised swarm is the textbook PSO update: for the same random draws the per-particle
oracle (epso.planners.pso.reference) finds the same best positions and fitness."""

from __future__ import annotations

import numpy as np
import pytest

from epso.planners import map_cache, resolve_params
from epso.planners.pso.fitness import Fitness, euclidean_distance
from epso.planners.pso.reference import RecordingRng, reference_swarm
from epso.planners.pso.swarm import swarm_search
from epso.scenario import load_scenario


@pytest.mark.parametrize("planner", ["mpso"])
def test_vectorised_swarm_matches_the_per_particle_oracle(planner):
    s = load_scenario("thesis-env2")
    params = resolve_params(s, planner, {"swarm_size": 24}).swarm
    grid = map_cache(s, params.resolution_m).grid
    centers = np.array([r.start for r in s.robots], dtype=float)
    goals = np.array([r.goal for r in s.robots], dtype=float)
    fit = Fitness(grid, euclidean_distance(goals), centers, s.robot.radius + 0.05, params)
    for seed in (0, 1):
        rec = RecordingRng(np.random.default_rng(seed))
        vec = swarm_search(rec, centers, fit, params, (grid.width, grid.height))
        pos, f = reference_swarm(rec.draws, centers, fit, params, (grid.width, grid.height))
        np.testing.assert_allclose(pos, vec.best, atol=1e-9)
        np.testing.assert_allclose(f, vec.best_fitness, atol=1e-9)
        assert np.all(np.linalg.norm(vec.best - goals, axis=1) < np.linalg.norm(centers - goals, axis=1))
