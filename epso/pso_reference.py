"""The per-particle reference swarm: the oracle the vectorised swarm (epso.pso.swarm_search) is checked against.

The same PSO update (eq. 3.1-3.2) written the naive way, one robot and one particle at a
time, replaying the random numbers the vectorised search drew (``RecordingRng``), so for
the same draws both must find the same best positions. Tests use it to prove the array
code is the textbook update; ``epso-sim bench`` uses it as the evaluations-per-second
baseline. Imports epso.pso only.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from epso.pso import DistanceFn, Fitness, SwarmParams, coefficient_schedule, project_into_disc


class RecordingRng:
    """Wraps a Generator and keeps every array it hands out, in order, so the oracle can replay them."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.draws: list[np.ndarray] = []

    def uniform(self, *args: Any, **kwargs: Any) -> np.ndarray:
        """Generator.uniform, recorded."""
        a = self.rng.uniform(*args, **kwargs)
        self.draws.append(a)
        return a

    def random(self, *args: Any, **kwargs: Any) -> np.ndarray:
        """Generator.random, recorded."""
        a = self.rng.random(*args, **kwargs)
        self.draws.append(a)
        return a


def reference_swarm(
    draws: list[np.ndarray], centers: np.ndarray, fitness: Fitness, params: SwarmParams, bounds: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """Best position (R, 2) and fitness (R,) per robot from one search, particle by particle, replaying ``draws``."""
    best_pos, best_fit = [], []
    for r in range(len(centers)):
        sub = Fitness(fitness.grid, _row(fitness.distance, r, len(centers)), centers[r : r + 1], fitness.radius,
                      params)
        pos, fit = _one_robot(draws, r, centers, lambda p, sub=sub: float(sub(p[None, None])[0, 0]), params, bounds)
        best_pos.append(pos)
        best_fit.append(fit)
    return np.array(best_pos), np.array(best_fit)


def _one_robot(
    draws: list[np.ndarray], r: int, centers: np.ndarray, f: Callable[[np.ndarray], float], params: SwarmParams,
    bounds: tuple[float, float],
) -> tuple[np.ndarray, float]:
    """Robot r's swarm, one particle at a time."""
    n_p, radius = params.swarm_size, params.search_radius_m
    ang, rad = draws[0], radius * np.sqrt(draws[1])
    vmax = params.velocity_limit * radius
    disc = centers[r : r + 1]
    x: list[np.ndarray] = []
    v = [np.zeros(2) for _ in range(n_p)]
    for i in range(n_p):
        p = centers[r] + rad[r, i] * np.array([np.cos(ang[r, i]), np.sin(ang[r, i])])
        x.append(project_into_disc(p[None, None], disc, radius, bounds)[0, 0])
    pb = [xi.copy() for xi in x]
    pbf = [f(xi) for xi in x]
    g = int(np.argmin(pbf))
    for k, (w, c1, c2) in enumerate(coefficient_schedule(params)):
        r1, r2 = draws[2 + 2 * k][r], draws[3 + 2 * k][r]
        gbest = pb[g].copy()
        for i in range(n_p):
            v[i] = w * v[i] + c1 * r1[i] * (pb[i] - x[i]) + c2 * r2[i] * (gbest - x[i])
            speed = np.linalg.norm(v[i])
            if speed > vmax:
                v[i] = v[i] * (vmax / speed)
            x[i] = project_into_disc((x[i] + v[i])[None, None], disc, radius, bounds)[0, 0]
            fi = f(x[i])
            if fi < pbf[i]:
                pb[i], pbf[i] = x[i].copy(), fi
        g = int(np.argmin(pbf))
    return pb[g], pbf[g]


def _row(distance: DistanceFn, r: int, n_r: int) -> DistanceFn:
    """Distance function of robot r alone, from the all-robot one."""

    def one(points: np.ndarray) -> np.ndarray:
        full = np.zeros((n_r, *points.shape[1:]))
        full[r] = points[0]
        return distance(full)[r : r + 1]

    return one
