"""The per-particle reference swarm: the oracle the vectorised swarm (swarm.swarm_search) is checked against.

The same PSO update (eq. 3.1-3.2) written the naive way, one robot and one particle at a
time, replaying the random numbers the vectorised search drew (``RecordingRng``), so for
the same draws both must find the same best positions. Tests use it to prove the array
code is the textbook update; ``epso-sim bench`` uses it as the evaluations-per-second
baseline. Imports epso.planners.pso.swarm only.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from epso.planners.pso.config import SwarmParams, coefficient_schedule
from epso.planners.pso.fitness import DistanceFn, Fitness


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
    draws: list[np.ndarray],
    centers: np.ndarray,
    fitness: Fitness,
    params: SwarmParams,
    bounds: tuple[float, float],
    coefficients: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Best position (R, 2) and fitness (R,) per robot from one search, particle by particle, replaying ``draws``.

    ``coefficients`` (n, 3) are w, c1, c2 per update, as given to ``swarm_search``.
    """
    coefficients = coefficient_schedule(params) if coefficients is None else coefficients
    best_pos, best_fit = [], []
    for r in range(len(centers)):
        sub = Fitness(fitness.grid, _row(fitness.distance, r, len(centers)), centers[r : r + 1], fitness.radius,
                      params)
        pos, fit = _one_robot(draws, r, centers[r], lambda p, sub=sub: float(sub(p[None, None])[0, 0]), params,
                              bounds, coefficients)
        best_pos.append(pos)
        best_fit.append(fit)
    return np.array(best_pos), np.array(best_fit)


def _one_robot(
    draws: list[np.ndarray], r: int, center: np.ndarray, f: Callable[[np.ndarray], float], params: SwarmParams,
    bounds: tuple[float, float], coefficients: np.ndarray,
) -> tuple[np.ndarray, float]:
    """Robot r's swarm, one particle at a time: eq. 3.1-3.2 with this config's init, limit and bounds."""
    n_p, radius = params.swarm_size, params.search_radius_m
    ang, rad = draws[0][r], radius * np.sqrt(draws[1][r])
    moving = params.initial_speed > 0
    x, v = [], []
    for i in range(n_p):
        x.append(_inside(center + rad[i] * np.array([np.cos(ang[i]), np.sin(ang[i])]), center, params, bounds))
        if moving:
            speed = params.initial_speed * radius * np.sqrt(draws[3][r, i])
            v.append(speed * np.array([np.cos(draws[2][r, i]), np.sin(draws[2][r, i])]))
        else:
            v.append(np.zeros(2))
    pb = [xi.copy() for xi in x]
    pbf = [f(xi) for xi in x]
    g = int(np.argmin(pbf))
    first = 4 if moving else 2
    vmax = params.velocity_limit * radius
    for k, (w, c1, c2) in enumerate(coefficients):
        r1, r2 = draws[first + 2 * k][r], draws[first + 2 * k + 1][r]
        gbest = pb[g].copy()
        for i in range(n_p):
            v[i] = w * v[i] + c1 * r1[i] * (pb[i] - x[i]) + c2 * r2[i] * (gbest - x[i])
            speed = float(np.linalg.norm(v[i]))
            if vmax > 0 and speed > vmax:
                v[i] = v[i] * (vmax / speed)
            x[i] = _inside(x[i] + v[i], center, params, bounds)
            fi = f(x[i])
            if fi < pbf[i]:
                pb[i], pbf[i] = x[i].copy(), fi
        g = int(np.argmin(pbf))
    return pb[g], pbf[g]


def _inside(p: np.ndarray, center: np.ndarray, params: SwarmParams, bounds: tuple[float, float]) -> np.ndarray:
    """One particle pulled into its disc (when confined) and the world rectangle, written out by hand."""
    if params.confine_to_disc:
        d = p - center
        dist = float(np.hypot(d[0], d[1]))
        if dist > params.search_radius_m:
            p = center + d * (params.search_radius_m / dist)
    return np.array([min(max(p[0], 0.0), bounds[0]), min(max(p[1], 0.0), bounds[1])])


def _row(distance: DistanceFn, r: int, n_r: int) -> DistanceFn:
    """Distance function of robot r alone, from the all-robot one."""

    def one(points: np.ndarray) -> np.ndarray:
        full = np.zeros((n_r, *points.shape[1:]))
        full[r] = points[0]
        return distance(full)[r : r + 1]

    return one
